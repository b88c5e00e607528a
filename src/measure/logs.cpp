#include "measure/logs.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace granflow::measure {

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
    out_.open(path_ + ".part", std::ios::binary | std::ios::trunc);
    if (!out_) throw std::runtime_error("cannot write " + path_ + ".part: " + std::strerror(errno));
}

AtomicFile::~AtomicFile() {
    if (!committed_ && out_.is_open()) out_.close();
}

void AtomicFile::commit() {
    out_.flush();
    const bool ok = static_cast<bool>(out_);
    out_.close();
    if (!ok) throw std::runtime_error("writing " + path_ + ".part failed");
    if (std::rename((path_ + ".part").c_str(), path_.c_str()) != 0)
        throw std::runtime_error("cannot rename " + path_ + ".part: " + std::strerror(errno));
    committed_ = true;
}

std::string format_double(double v) {
    if (std::isnan(v)) return "nan";
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    char buf[64];
    auto res = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, res.ptr);
}

void write_text_file(const std::string& path, const std::string& text) {
    AtomicFile f(path);
    f.out() << text;
    f.commit();
}

std::string read_text_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

}  // namespace granflow::measure
