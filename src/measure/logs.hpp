// Output files. Every file is written under "<name>.part" and renamed to its name only when it is
// complete, so a file with its final name is never half-written.
#pragma once
#include <fstream>
#include <string>
#include <vector>

namespace granflow::measure {

class AtomicFile {
public:
    explicit AtomicFile(std::string path);  // opens path + ".part"; throws on failure
    ~AtomicFile();                          // an uncommitted file keeps its .part name
    std::ofstream& out() { return out_; }
    void commit();                          // flush, close, rename to the final name
    const std::string& path() const { return path_; }

private:
    std::string path_;
    std::ofstream out_;
    bool committed_ = false;
};

// Shortest text that reads back to the same double ("nan", "inf" for non-finite values).
std::string format_double(double v);

void write_text_file(const std::string& path, const std::string& text);
// The whole file, bytes as they are ("" when it cannot be read).
std::string read_text_file(const std::string& path);

}  // namespace granflow::measure
