"""LAMMPS text dumps (dump custom and dump local, as LAMMPS and LIGGGHTS write them) parsed
independently of granflow's reader, for the Python checks of tests/: frames(path) gives
[(time or None, step, columns, rows)], a frame's time from its ITEM: TIME (dump_modify time yes),
its rows as lists of floats in the columns' order."""


def frames(path):
    out = []
    with open(path) as f:
        lines = f.read().split("\n")
    i, t = 0, None
    while i < len(lines):
        if lines[i].strip() == "ITEM: TIME":
            t = float(lines[i + 1])
            i += 2
        elif lines[i].startswith("ITEM: TIMESTEP"):
            step = int(lines[i + 1])
            n = int(lines[i + 3])
            j = i + 4
            while not (lines[j].startswith("ITEM: ATOMS") or lines[j].startswith("ITEM: ENTRIES")):
                j += 1
            cols = lines[j].split()[2:]
            rows = [list(map(float, line.split())) for line in lines[j + 1:j + 1 + n]]
            out.append((t, step, cols, rows))
            t = None
            i = j + 1 + n
        else:
            i += 1
    return out
