// Reading inputs and writing outputs of zcal-cli (docs/DESIGN.md section 5).
//
// Inputs are read as streams, a piece at a time, up to a limit (1 GiB; the
// environment variable ZCAL_CLI_MAX_INPUT_BYTES lowers it, for tests): a
// regular file, '-' (stdin), a FIFO or a character device alike. A directory,
// a block device or a socket is refused by name.
//
// Output files are all or nothing: see OutputFiles.
#ifndef ZCAL_HOST_IO_HPP
#define ZCAL_HOST_IO_HPP

#include <cstddef>
#include <functional>
#include <streambuf>
#include <string>
#include <vector>

namespace zc {

constexpr std::size_t kMaxInputBytes = std::size_t(1) << 30;  // 1 GiB
constexpr const char *kInputLimitEnv = "ZCAL_CLI_MAX_INPUT_BYTES";

// The limit in force (kMaxInputBytes, or less from the environment); false
// with *err when the environment variable is not an integer in 1..kMaxInputBytes.
bool input_limit(std::size_t *bytes, std::string *err);

// printf into a string (at most 511 characters): the tools' number formatting.
std::string fmt(const char *f, ...) __attribute__((format(printf, 1, 2)));

// "stdin" for "-", else the path.
std::string input_name(const std::string &path);

// Called with each piece read; returning false stops the reading.
using InputSink = std::function<bool(const char *data, std::size_t len)>;

enum class ReadResult { Done, Stopped, Failed };

// Read path ("-": stdin) into sink. Done: the whole input was given to the
// sink (*bytes of it; 0 for an empty input). Stopped: the sink returned false.
// Failed: *err says why (cannot open, is a directory, over the limit, a read
// error), naming the input.
ReadResult read_input(const std::string &path, const InputSink &sink, std::size_t *bytes, std::string *err);

// The whole input as text (small files: calibration YAML). An empty input is an error.
bool read_input_text(const std::string &path, std::string *out, std::string *err);

// The output files of one command, all or nothing. add() writes each file at
// once to a temporary file in its target's folder (every write checked, then
// fsync and close); commit() renames them all into place. When anything fails,
// or commit() is never reached, the temporary files (and the folders
// make_dir() created) are removed and no target is touched.
//
// A target that exists and cannot be renamed over, a character device or a
// FIFO (/dev/null, /dev/full, a named pipe), is written directly by commit(),
// every write checked, before any rename. A directory, a block device or a
// socket as a target is refused, as is one target given for two outputs.
// Symbolic links are followed: the file they point to is replaced.
class OutputFiles {
public:
    OutputFiles() = default;
    ~OutputFiles();
    OutputFiles(const OutputFiles &) = delete;
    OutputFiles &operator=(const OutputFiles &) = delete;

    // Create the folder dir unless it exists (removed again on failure, if still empty).
    bool make_dir(const std::string &dir, std::string *err);
    bool add(const std::string &path, const void *data, std::size_t size, std::string *err);
    bool add(const std::string &path, const std::string &text, std::string *err) {
        return add(path, text.data(), text.size(), err);
    }
    bool commit(std::string *err);
    void discard();
    // The targets as given to add(), in order.
    std::vector<std::string> targets() const;

private:
    struct Entry {
        std::string given, real;  // the path as given; what it resolves to
        std::string temp;         // temporary file (empty once renamed into place)
        std::string backup;       // a hard link to the file it replaces, while commit() runs
        bool direct = false;      // a device or FIFO, written by commit() from direct_data
        std::string direct_data;
    };
    bool resolve(const std::string &path, std::string *real, std::string *err) const;
    bool stage_file(Entry *e, const void *data, std::size_t size, std::string *err);
    bool write_direct(const Entry &e, std::string *err);
    void roll_back(std::size_t renamed);
    std::vector<Entry> entries_;
    std::vector<std::string> made_dirs_;
    bool committed_ = false;
};

// While it lives, std::cout writes to file descriptor 1 through a buffer that
// keeps the first write error (stdio's loses it when it flushes by itself), so
// that flush_stdout() can say what failed. Create it first thing in main().
class CheckedStdout {
public:
    CheckedStdout();
    ~CheckedStdout();  // flushes, then gives std::cout its own buffer back
    CheckedStdout(const CheckedStdout &) = delete;
    CheckedStdout &operator=(const CheckedStdout &) = delete;

private:
    std::streambuf *old_;
};

// Flush std::cout and stdout; false with *err naming stdout when a write to
// it failed (now or earlier).
bool flush_stdout(std::string *err);

}  // namespace zc

#endif
