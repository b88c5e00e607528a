#!/usr/bin/env python3
"""Fails on any C++ function longer than the limit (120 lines) in src/, python/ and bench/.

A function's length is its lines from the line naming it to its closing brace, inclusive, as
universal-ctags reports them (`--fields=+ne`: the start line and the `end` field; kind `f`,
function definitions: free and member functions, those defined in a class, templates, lambdas;
a lambda counts on its own and inside its function). ctags does not expand macros, and a macro
invocation without a semicolon (an X-macro list) hides the next definition from it, so every
function-like macro the files define is passed to it as empty (`-D NAME(...)=`).

Two guards keep a wrong ctags from passing the check:
- a self-test first runs the check on generated C++ whose functions' spans are known by
  construction (templates, lambdas, members, braces inside strings, comments and raw strings, a
  function of limit + 1 lines and one of the limit);
- a brace scan of each file (comments, strings and preprocessor lines blanked) finds every block
  opened at file, namespace or class level after a header with parentheses, i.e. a function's
  body; one longer than the limit (counted from its header's first line) that ctags reports as no
  function ending on its closing line fails too, as one ctags missed. ctags 5.9 misses, e.g., a
  function template of two type parameters returning one of them.
Usage:
  check_function_length.py [--max N] [--list] [REPO_ROOT]
    --list   print every function with its length, longest first (the check still runs)
Exit 0 when every function is within the limit, 1 naming file:line, function and length for each
one over it (or when the self-test fails), 77 (skip) when universal-ctags is not installed.
"""
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

DIRS = ("src", "python", "bench")
SUFFIXES = (".cpp", ".hpp", ".h", ".cc", ".cxx")
DEFINE = re.compile(r"^\s*#\s*define\s+([A-Za-z_]\w*)\(", re.M)
NEXT = re.compile(r"\s*(\S)")


def ctags_functions(paths, macros):
    """(path, line, end or None, qualified name) of every function definition ctags finds."""
    cmd = ["ctags", "--output-format=json", "--fields=+ne", "--kinds-C++=f", "--languages=C++",
           "--language-force=C++", "-f", "-"]
    for m in sorted(macros):
        cmd += ["-D", m + "(...)="]
    out = subprocess.run(cmd + list(paths), check=True, capture_output=True, text=True).stdout
    found = []
    for line in out.splitlines():
        tag = json.loads(line)
        if tag.get("_type") != "tag" or tag.get("kind") != "function":
            continue
        scope = tag.get("scope", "")
        name = tag["name"]
        if name.startswith("__anon"):
            name = "a lambda in " + (scope or "file scope")
        elif scope:
            name = scope + "::" + name
        found.append((tag["path"], tag["line"], tag.get("end"), name))
    return found


def blank(text):
    """The text with comments, string and character literals and preprocessor lines replaced by
    spaces (newlines kept, so line numbers stay)."""
    out = list(text)
    i, n = 0, len(text)

    def erase(a, b):
        for k in range(a, b):
            if out[k] != "\n":
                out[k] = " "

    at_line_start = True
    while i < n:
        c = text[i]
        if c == "\n":
            at_line_start = True
            i += 1
            continue
        if at_line_start and c == "#":  # a preprocessor line, with its continuations
            j = i
            while j < n and not (text[j] == "\n" and text[j - 1] != "\\"):
                j += 1
            erase(i, j)
            i = j
            continue
        if not c.isspace():
            at_line_start = False
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            erase(i, j)
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            erase(i, j)
            i = j
        elif c == "R" and text.startswith('R"', i) and not (i and (text[i - 1].isalnum() and
                                                                   text[i - 1] not in "uUL8")):
            k = text.find("(", i + 2)
            delim = text[i + 2:k]
            j = text.find(")" + delim + '"', k)
            j = n if j < 0 else j + len(delim) + 2
            erase(i, j)
            i = j
        elif c == '"' or (c == "'" and not (i and (text[i - 1].isalnum() or text[i - 1] == "_")
                                            and not re.search(r"(^|\W)(u8|[uUL])$",
                                                              text[max(0, i - 3):i]))):
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            erase(i, min(j + 1, n))
            i = j + 1
        else:
            i += 1
    return "".join(out)


def header_kind(h):
    """What a block opened after the header h is: namespace, class, data or function."""
    h = " ".join(h.split())
    while True:  # leading attributes and template parameter lists
        m = re.match(r"(\[\[.*?\]\]|template\s*<)\s*", h)
        if not m:
            break
        if m.group(1).startswith("[["):
            h = h[m.end():]
            continue
        depth, k = 1, m.end()
        while k < len(h) and depth:
            depth += {"<": 1, ">": -1}.get(h[k], 0)
            k += 1
        h = h[k:].lstrip()
    if re.match(r"((inline\s+)?namespace\b|extern\s*$)", h) or not h:
        return "namespace"
    if re.match(r"(typedef\s+)?(class|struct|union|enum)\b", h):
        return "class"
    paren = h.find("(")
    equals = re.search(r"(?<![=!<>])=(?!=)", h)
    if paren < 0 or (equals and equals.start() < paren):
        return "data"
    return "function"


def brace_blocks(text):
    """(first header line, opening line, closing line) of every function body opened at file,
    namespace or class level, found by matching braces in the blanked text."""
    clean = blank(text)
    line_of = []
    no = 1
    for ch in clean:
        line_of.append(no)
        no += ch == "\n"
    stack = []  # (kind, header start index, open index)
    start = 0   # where the current statement's header begins
    parens = 0  # open parentheses: a brace inside them (a default argument's {}) is no block
    blocks = []
    for i, ch in enumerate(clean):
        if ch in "()":
            parens += 1 if ch == "(" else -1
        elif ch == "{":
            enclosing = stack[-1][0] if stack else "namespace"
            if parens > 0 or enclosing not in ("namespace", "class"):
                kind = "inner"
            else:
                kind = header_kind(clean[start:i])
            stack.append((kind, start, i))
            if kind != "inner":
                start = i + 1
        elif ch == "}":
            if not stack:
                continue
            kind, hstart, opened = stack.pop()
            if kind == "inner":
                continue
            m = NEXT.match(clean, i + 1)
            after = m.group(1) if m else ""
            if kind == "function" and after in (",", "{"):
                start = hstart  # a member's brace initialiser: the header goes on
                continue
            if kind == "function":
                k = hstart
                while k < opened and clean[k].isspace():
                    k += 1
                blocks.append((line_of[k], line_of[opened], line_of[i]))
            start = i + 1
        elif parens == 0 and (ch == ";" or (ch == ":" and stack and stack[-1][0] == "class" and
                                            re.search(r"(public|private|protected)\s*$",
                                                      clean[start:i]))):
            start = i + 1
    return blocks


def check(root, paths, limit):
    """(rows: (length, file, line, name) of every function, problems) for the files."""
    macros = set()
    texts = {}
    for p in paths:
        with open(p, encoding="utf-8", errors="replace") as f:
            texts[p] = f.read()
        macros.update(DEFINE.findall(texts[p]))
    rows, problems = [], []
    ends = {}
    for path, line, end, name in ctags_functions(paths, macros):
        rel = os.path.relpath(path, root)
        if end is None:
            problems.append(f"{rel}:{line}: {name}: ctags gives no end line")
            continue
        ends.setdefault(path, []).append((line, end))
        n = end - line + 1
        rows.append((n, rel, line, name))
        if n > limit:
            problems.append(f"{rel}:{line}: {name} is {n} lines (limit {limit})")
    for p in paths:
        for first, opened, closed in brace_blocks(texts[p]):
            if closed - first + 1 <= limit:
                continue
            if not any(e == closed and first <= s <= opened for s, e in ends.get(p, [])):
                problems.append(f"{os.path.relpath(p, root)}:{first}: a function body of "
                                f"{closed - first + 1} lines (to line {closed}; limit {limit}) "
                                "that ctags does not report")
    return rows, problems


def self_test(limit):
    """Runs the check on generated C++ with known spans; returns a list of mismatches."""
    lines = []
    expected = {}  # short name -> (start, end), 1-based inclusive

    def add(name, body):
        start = len(lines) + 1 + next(i for i, l in enumerate(body) if name + "(" in l)
        lines.extend(body)
        expected[name] = (start, len(lines))

    def filler(n):
        return ["    x += %d;" % i for i in range(n)]

    lines += ["#define LIST(X) X(1) X(2)", "#define DECLARE(n) int declared##n();", ""]
    # limit + 1 lines: the name line, limit - 1 statements, the closing brace.
    add("too_long", ["int too_long(int x) {"] + filler(limit - 1) + ["}"])
    lines.append("LIST(DECLARE)")  # no semicolon: hides the next definition without -D
    add("at_limit", ["int at_limit(int x) {"] + filler(limit - 2) + ["}"])
    lines.append("")
    add("templated", ["template <class T>", "    requires true",
                      "T templated(const T& a,", "            int b) {",
                      "    auto f = [&](int k) {", "        return a + k;", "    };",
                      "    return f(b);", "}"])
    expected["lambda"] = (expected["templated"][0] + 2, expected["templated"][0] + 4)
    lines.append("")
    add("tricky", ["int tricky() {", '    const char* s = "} {";', "    // } not the end",
                   "    char c = '}';", '    const char* r = R"(})";', "    /* } */",
                   "    return s[0] + c + r[0] + 1'000;", "}"])
    lines += ["", "struct Holder {", "  public:"]
    add("inside", ["    int inside() const {", "        return 1;", "    }"])
    lines += ["    int outside();", "};", ""]
    add("outside", ["int Holder::outside() {", "    return 2;", "}"])
    lines += ["", "namespace {"]
    add("hidden", ["int hidden() { return 3; }"])
    lines += ["}  // namespace", ""]
    # What ctags 5.9 does not see: the brace scan must report it.
    missed = len(lines) + 1
    lines += ["template <class T, class U>", "T unseen(T x) {"] + filler(limit) + ["}"]

    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "sample.cpp")
        with open(path, "w") as f:
            f.write("\n".join(lines) + "\n")
        rows, found = check(tmp, [path], limit)
    got = {}
    for n, _, line, name in rows:
        short = "lambda" if name.startswith("a lambda in ") else name.split("::")[-1]
        got[short] = (line, line + n - 1)
    problems = []
    for name, span in expected.items():
        if got.get(name) != span:
            problems.append(f"self-test: ctags gives {name} lines {got.get(name)}, "
                            f"it spans {span}")
    want = [f"sample.cpp:{expected['too_long'][0]}: too_long is {limit + 1} lines",
            f"sample.cpp:{missed}: a function body of {limit + 3} lines"]
    if len(found) != 2 or not all(f.startswith(w) for f, w in zip(found, want)):
        problems.append("self-test: the check reports\n  " + "\n  ".join(found) +
                        "\ninstead of\n  " + "\n  ".join(want))
    return problems


def main():
    args = sys.argv[1:]
    limit = 120
    listing = False
    if "--max" in args:
        i = args.index("--max")
        limit = int(args[i + 1])
        del args[i:i + 2]
    if "--list" in args:
        listing = True
        args.remove("--list")
    root = os.path.realpath(args[0] if args else ".")

    ctags = shutil.which("ctags")
    version = ""
    if ctags:
        version = subprocess.run([ctags, "--version"], capture_output=True, text=True).stdout
    if "Universal Ctags" not in version:
        print("check_function_length: universal-ctags is not installed (scripts/setup.sh)")
        return 77

    problems = self_test(limit)
    if problems:
        print("\n".join(problems))
        print("check_function_length: the self-test failed: this ctags or the brace scan is "
              "wrong, the check cannot run")
        return 1

    paths = []
    for d in DIRS:
        for base, dirs, files in os.walk(os.path.join(root, d)):
            dirs.sort()
            paths += [os.path.join(base, f) for f in sorted(files) if f.endswith(SUFFIXES)]
    rows, problems = check(root, paths, limit)
    if not rows:
        print(f"check_function_length: ctags found no function in {', '.join(DIRS)}")
        return 1
    if listing:
        for n, rel, line, name in sorted(rows, key=lambda r: (-r[0], r[1], r[2])):
            print(f"{n:5d} {rel}:{line} {name}")
    if problems:
        print("\n".join(problems))
        print(f"check_function_length: {len(problems)} over {limit} lines among {len(rows)} "
              "functions: split each along its phases")
        return 1
    print(f"check_function_length: all {len(rows)} functions in {', '.join(DIRS)} within "
          f"{limit} lines (longest {max(rows)[0]})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
