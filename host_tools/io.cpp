// Inputs as bounded streams, outputs all or nothing. See io.hpp.
#include "io.hpp"

#include <cstdarg>
#include <cstdio>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace zc {

namespace {

constexpr std::size_t kReadPiece = 64 * 1024;
std::size_t g_temp_counter = 0;

std::string sys_error(int e) { return e != 0 ? std::strerror(e) : "unknown error"; }

// Why a file of this type is neither read nor written; nullptr when it can be.
const char *refused_kind(mode_t m) {
    if (S_ISDIR(m)) return "is a directory";
    if (S_ISBLK(m)) return "is a block device, not a file";
    if (S_ISSOCK(m)) return "is a socket, not a file";
    return nullptr;
}

std::string limit_text(std::size_t bytes) {
    std::string s = std::to_string(bytes) + " bytes";
    return s + (bytes == kMaxInputBytes ? " (1 GiB)" : std::string(" (lowered by ") + kInputLimitEnv + ")");
}

int open_input(const std::string &path, std::string *err) {
    if (path == "-") return STDIN_FILENO;
    struct stat st;
    if (stat(path.c_str(), &st) != 0) {
        *err = "cannot read " + path + ": " + sys_error(errno);
        return -1;
    }
    if (const char *why = refused_kind(st.st_mode)) {
        *err = "cannot read " + path + ": " + why;
        return -1;
    }
    int fd;
    do fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
    while (fd < 0 && errno == EINTR);
    if (fd < 0) *err = "cannot read " + path + ": " + sys_error(errno);
    return fd;
}

ReadResult read_fd(int fd, const std::string &name, std::size_t limit, const InputSink &sink, std::size_t *bytes,
                   std::string *err) {
    struct stat st;
    if (fstat(fd, &st) != 0) {
        *err = "cannot read " + name + ": " + sys_error(errno);
        return ReadResult::Failed;
    }
    if (const char *why = refused_kind(st.st_mode)) {
        *err = "cannot read " + name + ": " + why;
        return ReadResult::Failed;
    }
    if (S_ISREG(st.st_mode) && static_cast<unsigned long long>(st.st_size) > limit) {
        *err = "cannot read " + name + ": it has " + std::to_string(st.st_size) +
               " bytes, more than the input limit of " + limit_text(limit);
        return ReadResult::Failed;
    }
    std::vector<char> buf(kReadPiece);
    for (;;) {
        ssize_t n = read(fd, buf.data(), buf.size());
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) {
            *err = "cannot read " + name + ": " + sys_error(errno);
            return ReadResult::Failed;
        }
        if (n == 0) return ReadResult::Done;
        if (static_cast<std::size_t>(n) > limit - *bytes) {
            *err = "cannot read " + name + ": more than the input limit of " + limit_text(limit) + "; stopped reading";
            return ReadResult::Failed;
        }
        *bytes += static_cast<std::size_t>(n);
        if (!sink(buf.data(), static_cast<std::size_t>(n))) return ReadResult::Stopped;
    }
}

bool write_all(int fd, const void *data, std::size_t size) {
    const char *p = static_cast<const char *>(data);
    while (size > 0) {
        ssize_t n = write(fd, p, size);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            if (n == 0) errno = EIO;
            return false;
        }
        p += n;
        size -= static_cast<std::size_t>(n);
    }
    return true;
}

// Write and close, both checked; errno of the first failure in *e.
bool write_and_close(int fd, const void *data, std::size_t size, bool sync, int *e) {
    bool ok = write_all(fd, data, size) && (!sync || fsync(fd) == 0);
    *e = ok ? 0 : errno;
    if (close(fd) != 0 && ok) {
        ok = false;
        *e = errno;
    }
    return ok;
}

// std::cout's buffer under CheckedStdout: fd 1, the first errno kept.
class FdOutBuf : public std::streambuf {
public:
    FdOutBuf() { setp(buf_, buf_ + sizeof buf_); }
    int error() const { return error_; }

protected:
    int overflow(int c) override {
        if (!drain()) return traits_type::eof();
        if (c != traits_type::eof()) {
            *pptr() = static_cast<char>(c);
            pbump(1);
        }
        return traits_type::not_eof(c);
    }
    int sync() override { return drain() ? 0 : -1; }

private:
    bool drain() {
        std::size_t n = static_cast<std::size_t>(pptr() - pbase());
        setp(buf_, buf_ + sizeof buf_);
        if (error_ == 0 && n > 0 && !write_all(STDOUT_FILENO, buf_, n)) error_ = errno != 0 ? errno : EIO;
        return error_ == 0;
    }
    char buf_[64 * 1024];
    int error_ = 0;
};

FdOutBuf *g_stdout_buf = nullptr;

}  // namespace

CheckedStdout::CheckedStdout() {
    std::fflush(stdout);
    g_stdout_buf = new FdOutBuf;
    old_ = std::cout.rdbuf(g_stdout_buf);
}

CheckedStdout::~CheckedStdout() {
    std::cout.flush();
    std::cout.rdbuf(old_);
    delete g_stdout_buf;
    g_stdout_buf = nullptr;
}

bool input_limit(std::size_t *bytes, std::string *err) {
    *bytes = kMaxInputBytes;
    const char *v = std::getenv(kInputLimitEnv);
    if (v == nullptr || *v == '\0') return true;
    unsigned long long x = 0;
    bool ok = std::strlen(v) <= 10;
    for (const char *p = v; ok && *p; ++p) {
        ok = *p >= '0' && *p <= '9';
        x = x * 10 + static_cast<unsigned>(*p - '0');
    }
    if (!ok || x < 1 || x > kMaxInputBytes) {
        *err = std::string(kInputLimitEnv) + "='" + v + "': expected a whole number of bytes in 1.." +
               std::to_string(kMaxInputBytes);
        return false;
    }
    *bytes = static_cast<std::size_t>(x);
    return true;
}

std::string input_name(const std::string &path) { return path == "-" ? "stdin" : path; }

std::string fmt(const char *f, ...) {
    char b[512];
    va_list ap;
    va_start(ap, f);
    std::vsnprintf(b, sizeof b, f, ap);
    va_end(ap);
    return b;
}

ReadResult read_input(const std::string &path, const InputSink &sink, std::size_t *bytes, std::string *err) {
    *bytes = 0;
    std::size_t limit = 0;
    if (!input_limit(&limit, err)) return ReadResult::Failed;
    int fd = open_input(path, err);
    if (fd < 0) return ReadResult::Failed;
    ReadResult r = read_fd(fd, input_name(path), limit, sink, bytes, err);
    if (fd != STDIN_FILENO) close(fd);
    return r;
}

bool read_input_text(const std::string &path, std::string *out, std::string *err) {
    std::string text;
    std::size_t n = 0;
    auto sink = [&](const char *d, std::size_t len) {
        text.append(d, len);
        return true;
    };
    if (read_input(path, sink, &n, err) != ReadResult::Done) return false;
    if (n == 0) {
        *err = input_name(path) + ": empty input (0 bytes)";
        return false;
    }
    *out = std::move(text);
    return true;
}

OutputFiles::~OutputFiles() {
    if (!committed_) discard();
}

bool OutputFiles::make_dir(const std::string &dir, std::string *err) {
    struct stat st;
    if (stat(dir.c_str(), &st) == 0) {
        if (S_ISDIR(st.st_mode)) return true;
        *err = "cannot write into " + dir + ": it exists and is not a directory";
        return false;
    }
    if (mkdir(dir.c_str(), 0777) != 0) {
        *err = "cannot create the folder " + dir + ": " + sys_error(errno);
        return false;
    }
    made_dirs_.push_back(dir);
    return true;
}

// The absolute path the output lands on: its folder resolved, and a symbolic
// link followed to the file it names (a dangling one is replaced).
bool OutputFiles::resolve(const std::string &path, std::string *real, std::string *err) const {
    std::size_t slash = path.find_last_of('/');
    std::string dir = slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
    std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
    if (base.empty() || base == "." || base == "..") {
        *err = "cannot write " + (path.empty() ? std::string("''") : path) + ": names a directory, not a file";
        return false;
    }
    char *d = realpath(dir.c_str(), nullptr);
    if (d == nullptr) {
        *err = "cannot write " + path + ": folder " + dir + ": " + sys_error(errno);
        return false;
    }
    std::string full = std::string(d) + (std::strcmp(d, "/") == 0 ? "" : "/") + base;
    std::free(d);
    struct stat lst;
    if (lstat(full.c_str(), &lst) == 0 && S_ISLNK(lst.st_mode)) {
        if (char *t = realpath(full.c_str(), nullptr)) {
            full = t;
            std::free(t);
        }
    }
    *real = full;
    return true;
}

bool OutputFiles::stage_file(Entry *e, const void *data, std::size_t size, std::string *err) {
    struct stat old;
    bool replaces = stat(e->real.c_str(), &old) == 0;
    std::size_t slash = e->real.find_last_of('/');  // e->real is absolute
    std::string dir = e->real.substr(0, slash + 1), base = e->real.substr(slash + 1, 100);
    int fd = -1;
    for (int tries = 0; fd < 0 && tries < 100; ++tries) {
        e->temp = dir + "." + base + ".zcal-tmp-" + std::to_string(getpid()) + "-" + std::to_string(g_temp_counter++);
        fd = open(e->temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        if (fd < 0 && errno != EEXIST) break;
    }
    if (fd < 0) {
        *err = "cannot write " + e->given + ": cannot create a file in " + dir + ": " + sys_error(errno);
        e->temp.clear();
        return false;
    }
    if (replaces) (void)fchmod(fd, old.st_mode & 07777);  // keep the replaced file's permissions
    int en = 0;
    if (!write_and_close(fd, data, size, true, &en)) {
        unlink(e->temp.c_str());
        e->temp.clear();
        *err = "cannot write " + e->given + ": " + sys_error(en);
        return false;
    }
    return true;
}

bool OutputFiles::add(const std::string &path, const void *data, std::size_t size, std::string *err) {
    Entry e;
    e.given = path;
    if (committed_) {
        *err = "cannot write " + path + ": the outputs were already committed";
        return false;
    }
    if (!resolve(path, &e.real, err)) return false;
    struct stat st;
    bool exists = stat(e.real.c_str(), &st) == 0;
    if (!exists && errno != ENOENT) {
        *err = "cannot write " + path + ": " + sys_error(errno);
        return false;
    }
    if (exists && !S_ISREG(st.st_mode)) {
        if (const char *why = refused_kind(st.st_mode)) {
            *err = "cannot write " + path + ": " + why;
            return false;
        }
        if (access(e.real.c_str(), W_OK) != 0) {  // a character device or a FIFO: written by commit()
            *err = "cannot write " + path + ": " + sys_error(errno);
            return false;
        }
        e.direct = true;
        e.direct_data.assign(static_cast<const char *>(data), size);
        entries_.push_back(std::move(e));
        return true;
    }
    if (exists && access(e.real.c_str(), W_OK) != 0) {  // a read-only file is not replaced behind its back
        *err = "cannot write " + path + ": " + sys_error(errno);
        return false;
    }
    for (const Entry &o : entries_)
        if (o.real == e.real) {
            *err = "cannot write " + path + ": it is the same file as " + o.given + ", given for another output";
            return false;
        }
    if (!stage_file(&e, data, size, err)) return false;
    entries_.push_back(std::move(e));
    return true;
}

bool OutputFiles::write_direct(const Entry &e, std::string *err) {
    int fd;
    do fd = open(e.real.c_str(), O_WRONLY | O_CLOEXEC);
    while (fd < 0 && errno == EINTR);
    int en = errno;
    if (fd >= 0 && write_and_close(fd, e.direct_data.data(), e.direct_data.size(), false, &en)) return true;
    *err = "cannot write " + e.given + ": " + sys_error(en);
    return false;
}

// Test hook: ZCAL_CLI_TEST_FAIL_RENAME=K makes the rename of the K-th output
// (from 0) fail with EIO, so that the roll-back can be tested (as root no
// permission makes a rename fail).
static std::size_t test_failing_rename() {
    static const std::size_t k = [] {
        const char *v = std::getenv("ZCAL_CLI_TEST_FAIL_RENAME");
        char *end = nullptr;
        unsigned long n = v != nullptr ? std::strtoul(v, &end, 10) : 0ul;
        return (v != nullptr && *v != '\0' && end != nullptr && *end == '\0') ? static_cast<std::size_t>(n)
                                                                              : static_cast<std::size_t>(-1);
    }();
    return k;
}

bool OutputFiles::commit(std::string *err) {
    for (const Entry &e : entries_)
        if (e.direct && !write_direct(e, err)) {
            discard();
            return false;
        }
    for (std::size_t k = 0; k < entries_.size(); ++k) {
        Entry &e = entries_[k];
        if (e.direct) continue;
        // A file about to be replaced keeps a hard link until every rename
        // has succeeded, so that a failure puts it back.
        struct stat st;
        if (lstat(e.real.c_str(), &st) == 0) {
            std::string b = e.temp;
            b.replace(b.rfind(".zcal-tmp-"), 10, ".zcal-old-");
            if (link(e.real.c_str(), b.c_str()) == 0) e.backup = b;
        }
        if (k != test_failing_rename() && rename(e.temp.c_str(), e.real.c_str()) == 0) {
            e.temp.clear();
            continue;
        }
        int en = k == test_failing_rename() ? EIO : errno;
        *err = "cannot write " + e.given + ": cannot rename " + e.temp + " to it: " + sys_error(en) +
               "; the outputs already renamed were rolled back";
        roll_back(k);
        discard();
        return false;
    }
    for (Entry &e : entries_)
        if (!e.backup.empty()) {
            unlink(e.backup.c_str());
            e.backup.clear();
        }
    committed_ = true;
    return true;
}

// Undo the first `renamed` entries' renames: a replaced file gets its old
// content back from its backup link, a new one is removed.
void OutputFiles::roll_back(std::size_t renamed) {
    for (std::size_t j = 0; j <= renamed && j < entries_.size(); ++j) {
        Entry &e = entries_[j];
        if (e.direct) continue;
        const bool moved = e.temp.empty();
        if (moved && !e.backup.empty()) {
            if (rename(e.backup.c_str(), e.real.c_str()) == 0) e.backup.clear();
        } else if (moved) {
            unlink(e.real.c_str());
        }
        if (!e.backup.empty()) unlink(e.backup.c_str());  // the target was never replaced
        e.backup.clear();
    }
}

void OutputFiles::discard() {
    for (const Entry &e : entries_)
        if (!e.temp.empty()) unlink(e.temp.c_str());
    for (auto d = made_dirs_.rbegin(); d != made_dirs_.rend(); ++d) rmdir(d->c_str());  // only if empty
    entries_.clear();
    made_dirs_.clear();
}

std::vector<std::string> OutputFiles::targets() const {
    std::vector<std::string> t;
    for (const Entry &e : entries_) t.push_back(e.given);
    return t;
}

bool flush_stdout(std::string *err) {
    errno = 0;
    std::cout.flush();
    int en = g_stdout_buf != nullptr ? g_stdout_buf->error() : 0;
    bool ok = en == 0 && std::fflush(stdout) == 0 && !std::ferror(stdout) && std::cout.good();
    if (!ok && en == 0) en = errno;
    if (!ok) *err = "cannot write stdout: " + (en != 0 ? sys_error(en) : std::string("a write failed"));
    return ok;
}

}  // namespace zc
