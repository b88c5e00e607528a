// Checkpoints of the physics state: everything a World and its Sources need to continue a run
// bit-identically (grain arrays in their current order, forces of the last step, the neighbour
// list's reference positions, random-number streams, arrival schedule, counters and exits).
//
// Bit-identical continuation needs the same neighbour list, not just the same grains: the list
// fixes the order in which forces are summed. The list is rebuilt at load from the reference
// positions it was built from; since the grains are already in that build's cell order, the
// rebuild's sort is the identity and the pairs come out the same.
//
// On disk a checkpoint is one record (RecordWriter, RecordReader; the run checkpoint of
// measure/run.cpp is one too, holding this one):
//
//   8 bytes   magic: a tag naming the kind of record and the format version in decimal digits
//             ("GFPHYS02": tag GFPHYS, version 2; "GFRUN003": tag GFRUN, version 3)
//   8 bytes   the record's whole length in bytes, uint64
//   ...       the payload (native byte order: a checkpoint is read by the build that wrote it)
//   4 bytes   CRC-32 of every byte before it, uint32
//
// A reader checks the tag, the version, the exact length and the CRC before it reads anything of
// the payload, so a damaged byte anywhere, a truncation at any length and bytes after the end are
// all found first, with one message, and nothing is changed. The CRC is CRC-32 as in ISO 3309 /
// ITU-T V.42, gzip (RFC 1952, section 8), zip and PNG (ISO/IEC 15948, Annex D): polynomial
// 0x04C11DB7 reflected (0xEDB88320), initial value and final xor 0xFFFFFFFF; check value
// 0xCBF43926 for the nine bytes "123456789". It detects every error burst of up to 32 bits (and
// so any one damaged byte) and misses other damage with probability 2^-32.
//
// Format history: version 1 (magic GFPHYS01) had no length and no CRC; version 2 adds them;
// version 3 adds, at the end, the tangential spring's contact history (World::save_history: the
// pairs' and the wall contacts' keys and displacements; empty for the viscous law). Version 2 is
// still read (as a state without history, which is what the viscous law it was written with has).
// The run record's own versions are listed at kRunFormat (measure/run.cpp).
#pragma once
#include <cstdint>
#include <cstring>
#include <istream>
#include <ostream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "physics/sources.hpp"
#include "physics/world.hpp"

namespace granflow::physics {

// A checkpoint that cannot be used: damaged, truncated, of another format version, or not a
// checkpoint. The message says which ("damaged or truncated checkpoint (...)", ...); callers
// prefix the file's name.
class CheckpointError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// CRC-32 (ISO 3309, RFC 1952) of bytes, continuing from crc (0 to start).
std::uint32_t crc32(std::string_view bytes, std::uint32_t crc = 0);

// The kind of a record: tag plus version digits make the 8-byte magic.
struct RecordFormat {
    const char* tag;   // "GFPHYS"; 1 to 7 characters
    unsigned version;  // written in the 8 - strlen(tag) digits after the tag, zero-padded
    const char* what;  // for messages: "physics checkpoint"
    unsigned oldest = 0;  // the oldest version this build also reads (for messages; 0: only `version`)
};

// Builds one record in memory: the header first, the payload as put, the CRC at finish().
class RecordWriter {
  public:
    explicit RecordWriter(const RecordFormat& f);
    template <class T>
    void put(const T& v) {
        bytes(&v, sizeof v);
    }
    template <class T, class A>
    void put_vec(const std::vector<T, A>& v) {
        put<std::uint64_t>(v.size());
        bytes(v.data(), v.size() * sizeof(T));
    }
    void put_string(std::string_view v) {
        put<std::uint64_t>(v.size());
        bytes(v.data(), v.size());
    }
    void bytes(const void* p, std::size_t n) { buf_.append(static_cast<const char*>(p), n); }
    // The complete record (length and CRC filled in); the writer is empty afterwards.
    std::string finish();

  private:
    std::string buf_;
};

// Reads one record: the constructor verifies the whole of it (magic, version, length, CRC) and
// throws CheckpointError when anything is wrong; the getters then read the payload in order.
class RecordReader {
  public:
    RecordReader(const RecordFormat& f, std::string_view record);
    template <class T>
    T get() {
        T v{};
        std::memcpy(&v, take(sizeof v).data(), sizeof v);
        return v;
    }
    // An array of at most max entries.
    template <class T, class A>
    void get_vec(std::vector<T, A>& v, std::uint64_t max = 1ULL << 32) {
        const auto n = get<std::uint64_t>();
        if (n > max || n > left() / sizeof(T))
            fail("an array of " + std::to_string(n) + " entries");
        v.resize(n);
        if (n) std::memcpy(v.data(), take(n * sizeof(T)).data(), n * sizeof(T));
    }
    std::string_view get_string() {
        const auto n = get<std::uint64_t>();
        if (n > left()) fail("a text of " + std::to_string(n) + " bytes");
        return take(n);
    }
    // Throws unless the payload has been read to its end.
    void finish() const;
    // Throws CheckpointError "damaged or truncated checkpoint (<what>: <why>)".
    [[noreturn]] void fail(const std::string& why) const;

  private:
    std::size_t left() const { return payload_.size() - at_; }
    std::string_view take(std::size_t n);
    const char* what_;
    std::string_view payload_;
    std::size_t at_ = 0;
};

// Reads the rest of a stream (a whole record is read before any of it is looked at).
std::string read_all(std::istream& in);

struct Checkpoint {
    static constexpr RecordFormat kFormat{"GFPHYS", 3, "physics checkpoint", 2};
    static constexpr RecordFormat kFormatV2{"GFPHYS", 2, "physics checkpoint"};

    // The record of the state (see the top of this file).
    static std::string record(const World& w, const Sources& src);
    static void save(std::ostream& out, const World& w, const Sources& src);

    // w and src must be freshly made from the same scene. The stream (to its end) or the record
    // must be exactly one record; everything in it is verified and read, and the neighbour list
    // rebuilt once on a list of its own, before w and src are changed: on a damaged, truncated,
    // foreign or other-version checkpoint, or a state that does not fit this scene (its list
    // would not rebuild in order, as after a change of channel or skin), they are left as they
    // were and CheckpointError says what is wrong.
    static void load(std::istream& in, World& w, Sources& src);
    static void load(std::string_view record, World& w, Sources& src);

    // The time and step of a record, verified as load verifies it.
    struct Info {
        double time = 0;
        std::uint64_t steps = 0;
    };
    static Info info(std::string_view record);
};

}  // namespace granflow::physics
