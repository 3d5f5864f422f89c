// Corner-file parser and writer. See corners.hpp for the format's limits.
//
// The parser reads the buffer once, line by line, and refuses the whole file
// at the first line that is not exactly one of:
//   (blank)                   only spaces / tabs
//   # anything                comment (may hold UTF-8)
//   image_size W H            once, before the first point; integers 1..65535
//   NAME X Y U V              one point; NAME of [A-Za-z0-9._/-], at most 255
//                             characters; |X|,|Y| <= 1e6; U in [-0.5, W-0.5],
//                             V in [-0.5, H-0.5]; numbers are finite decimals
// Fields are separated by spaces or tabs. A line is at most 1024 characters
// and ends in "\n", "\r\n" or "\r" (or at the end of the input).
// The points of a view are contiguous: a name that comes back after another
// view started is refused (the view would be split in two).
//
// Geometry (fewer than 4 points, duplicates, collinear points) is not judged
// here: the library refuses such a view by itself and the tools report it.
#include "corners.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string_view>
#include <unordered_map>

namespace zc {

std::size_t CornerSet::total_points() const {
    std::size_t n = 0;
    for (const CornerView &v : views) n += v.points.size();
    return n;
}

namespace {

bool name_char(char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
           c == '.' || c == '_' || c == '-' || c == '/';
}

// Printable for the error message: at most 40 characters, non-printables as '?'.
std::string quote(std::string_view s) {
    std::string q = "'";
    std::size_t n = s.size() < 40 ? s.size() : 40;
    for (std::size_t i = 0; i < n; ++i) {
        unsigned char c = static_cast<unsigned char>(s[i]);
        q += (c >= 0x20 && c < 0x7f) ? static_cast<char>(c) : '?';
    }
    if (s.size() > n) q += "...";
    return q + "'";
}

// Split on spaces and tabs, at most max_fields + 1 fields (so "too many" is seen).
std::size_t split(std::string_view line, std::string_view *f, std::size_t max_fields) {
    std::size_t n = 0, i = 0;
    while (i < line.size() && n <= max_fields) {
        while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
        if (i == line.size()) break;
        std::size_t j = i;
        while (j < line.size() && line[j] != ' ' && line[j] != '\t') ++j;
        f[n++] = line.substr(i, j - i);
        i = j;
    }
    return n;
}

// A finite decimal number filling the whole field ("+" allowed in front).
bool parse_real(std::string_view s, double *out, std::string *why) {
    std::string_view t = s;
    if (t.size() > 1 && t[0] == '+' && t[1] != '-' && t[1] != '+') t.remove_prefix(1);
    double d = 0;
    auto r = std::from_chars(t.data(), t.data() + t.size(), d, std::chars_format::general);
    if (r.ec == std::errc::result_out_of_range) {
        *why = quote(s) + " is out of the range of a double";
        return false;
    }
    if (r.ec != std::errc() || r.ptr != t.data() + t.size()) {
        *why = quote(s) + " is not a number";
        return false;
    }
    if (!std::isfinite(d)) {
        *why = quote(s) + " is not finite";
        return false;
    }
    *out = d;
    return true;
}

bool parse_side(std::string_view s, long *out) {
    if (s.empty() || s.size() > 6) return false;
    long v = 0;
    for (char c : s) {
        if (c < '0' || c > '9') return false;
        v = v * 10 + (c - '0');
    }
    if (v < 1 || v > kMaxImageSide) return false;
    *out = v;
    return true;
}

struct Parser {
    CornerSet set;
    ParseError *err;
    std::size_t lineno = 0;
    std::size_t size_line = 0;  // line of image_size, 0 = not seen
    std::unordered_map<std::string, std::size_t> seen;  // view name -> index

    bool fail(std::string msg) {
        err->line = lineno;
        err->message = std::move(msg);
        return false;
    }

    bool check_bytes(std::string_view line) {
        std::size_t first = line.find_first_not_of(" \t");
        bool comment = first != std::string_view::npos && line[first] == '#';
        for (std::size_t i = 0; i < line.size(); ++i) {
            unsigned char c = static_cast<unsigned char>(line[i]);
            bool ok = c == '\t' || (c >= 0x20 && c < 0x7f) || (comment && c >= 0x80);
            if (!ok) {
                char b[128];
                std::snprintf(b, sizeof b, "invalid byte 0x%02x at column %zu (%s)", c, i + 1,
                              c == 0 ? "a NUL byte: binary data, not a text corner file"
                                     : "not a text corner file?");
                return fail(b);
            }
        }
        return true;
    }

    bool image_size(const std::string_view *f, std::size_t n) {
        if (size_line != 0)
            return fail("image_size given twice (first on line " + std::to_string(size_line) + ")");
        if (!set.views.empty()) return fail("image_size must come before the first point");
        long w = 0, h = 0;
        if (n != 3 || !parse_side(f[1], &w) || !parse_side(f[2], &h))
            return fail("expected 'image_size W H' with W and H integers in 1..65535");
        set.width = static_cast<int>(w);
        set.height = static_cast<int>(h);
        size_line = lineno;
        return true;
    }

    bool point(const std::string_view *f, std::size_t n) {
        if (n < 5)
            return fail("truncated line: expected '<view> X Y u v', got " + std::to_string(n) +
                        (n == 1 ? " field" : " fields"));
        if (n > 5) return fail("too many fields: expected '<view> X Y u v'");
        if (size_line == 0) return fail("point before the image_size line (image_size W H must come first)");
        std::string name(f[0]);
        if (!valid_view_name(name))
            return fail("bad view name " + quote(f[0]) + ": 1 to 255 characters of [A-Za-z0-9._/-]");
        double x[4];
        static const char *what[4] = {"X", "Y", "u", "v"};
        for (int k = 0; k < 4; ++k) {
            std::string why;
            if (!parse_real(f[k + 1], &x[k], &why)) return fail(std::string(what[k]) + ": " + why);
        }
        if (std::fabs(x[0]) > kMaxBoardCoord || std::fabs(x[1]) > kMaxBoardCoord)
            return fail("board coordinate outside |X|,|Y| <= 1e6");
        if (!(x[2] >= -0.5 && x[2] <= set.width - 0.5) || !(x[3] >= -0.5 && x[3] <= set.height - 0.5)) {
            char b[160];
            std::snprintf(b, sizeof b, "pixel (%.6g, %.6g) outside the image: u in [-0.5, %.1f], v in [-0.5, %.1f]",
                          x[2], x[3], set.width - 0.5, set.height - 0.5);
            return fail(b);
        }
        if (set.views.empty() || set.views.back().name != name) {
            auto it = seen.find(name);
            if (it != seen.end()) {
                const CornerView &v = set.views[it->second];
                return fail("view " + quote(name) + " is split: its block (from line " +
                            std::to_string(v.first_line) +
                            ") already ended; the lines of one view must be contiguous");
            }
            if (set.views.size() >= kMaxViews) return fail("more than 65535 views");
            seen.emplace(name, set.views.size());
            set.views.push_back(CornerView{name, lineno, {}});
        }
        CornerView &v = set.views.back();
        if (v.points.size() >= kMaxPointsPerView) return fail("view has more than 65535 points");
        v.points.push_back(CornerPoint{x[0], x[1], x[2], x[3]});
        return true;
    }

    // Bytes first: an over-long line of binary data is named as binary data.
    bool line(std::string_view l) {
        if (!check_bytes(l)) return false;
        if (l.size() > kMaxLineChars)
            return fail("line longer than " + std::to_string(kMaxLineChars) + " characters");
        std::string_view f[6];
        std::size_t n = split(l, f, 5);
        if (n == 0 || f[0][0] == '#') return true;
        if (f[0] == "image_size") return image_size(f, n);
        return point(f, n);
    }
};

}  // namespace

bool valid_view_name(const std::string &s) {
    if (s.empty() || s.size() > kMaxNameChars) return false;
    for (char c : s)
        if (!name_char(c)) return false;
    return true;
}

struct CornerParser::Impl {
    ParseError err;
    Parser p;
    std::string pending;   // the current line's bytes so far, at most kMaxLineChars
    bool skip_lf = false;  // the last piece ended in '\r': a '\n' next completes its "\r\n"
    bool stopped = false;  // failed, or finished

    Impl() { p.err = &err; }

    // The line made of pending and s[0..n): judged, then forgotten.
    bool take_line(const char *s, std::size_t n) {
        std::string_view l(s, n);
        if (!pending.empty()) {
            pending.append(s, n);
            l = pending;
        }
        ++p.lineno;
        stopped = !p.line(l);
        pending.clear();
        return !stopped;
    }
};

CornerParser::CornerParser() : impl_(new Impl) {}
CornerParser::~CornerParser() = default;

const ParseError &CornerParser::error() const { return impl_->err; }

bool CornerParser::feed(const char *data, std::size_t len) {
    Impl &m = *impl_;
    if (m.stopped) return false;
    std::size_t i = 0;
    if (m.skip_lf && len > 0) {
        m.skip_lf = false;
        if (data[0] == '\n') i = 1;
    }
    while (i < len) {
        // Bounded scan: at most one character past the limit is looked at, so
        // an over-long line is refused without reading the rest of it.
        const std::size_t room = kMaxLineChars + 1 - m.pending.size();
        const std::size_t n = std::min(len - i, room);
        std::size_t j = i;
        while (j < i + n && data[j] != '\n' && data[j] != '\r') ++j;
        if (j == i + n && n < room) {  // the line goes on in the next piece
            m.pending.append(data + i, n);
            return true;
        }
        if (!m.take_line(data + i, j - i)) return false;  // an over-long line always fails here
        i = j + 1;  // data[j] is '\n' or '\r'
        if (data[j] == '\r') {
            if (i == len) m.skip_lf = true;
            else if (data[i] == '\n') ++i;
        }
    }
    return true;
}

bool CornerParser::finish(CornerSet *out) {
    Impl &m = *impl_;
    if (m.stopped) return false;
    if (!m.pending.empty() && !m.take_line("", 0)) return false;  // last line, no line end
    m.stopped = true;
    Parser &p = m.p;
    p.lineno = 0;
    if (p.size_line == 0) return p.fail("no 'image_size W H' line");
    if (p.set.views.empty()) return p.fail("no points");
    *out = std::move(p.set);
    return true;
}

bool parse_corners(const char *buf, std::size_t len, CornerSet *out, ParseError *err) {
    ParseError dummy;
    if (err == nullptr) err = &dummy;
    if (out == nullptr || (buf == nullptr && len != 0)) {
        err->line = 0;
        err->message = "no buffer";
        return false;
    }
    CornerParser p;
    if (p.feed(buf, len) && p.finish(out)) return true;
    *err = p.error();
    return false;
}

double board_coord(long k, double square) {
    char b[40];
    std::snprintf(b, sizeof b, "%.15g", static_cast<double>(k) * square);
    return std::strtod(b, nullptr);
}

std::string format_shortest(double d) {
    char b[64];
    auto r = std::to_chars(b, b + sizeof b, d);
    return std::string(b, r.ptr);
}

std::string format_shortest_float(float f) {
    char b[64];
    auto r = std::to_chars(b, b + sizeof b, f);
    return std::string(b, r.ptr);
}

void write_corners(std::ostream &os, const CornerSet &set, const std::vector<std::string> &comments,
                   int pixel_decimals) {
    for (const std::string &c : comments) os << "# " << c << '\n';
    os << "image_size " << set.width << ' ' << set.height << '\n';
    char b[64];
    for (const CornerView &v : set.views) {
        for (const CornerPoint &p : v.points) {
            os << v.name << ' ' << format_shortest(p.X) << ' ' << format_shortest(p.Y) << ' ';
            if (pixel_decimals == kPixelsFloat) {
                os << format_shortest_float(static_cast<float>(p.u)) << ' '
                   << format_shortest_float(static_cast<float>(p.v)) << '\n';
            } else if (pixel_decimals < 0) {
                os << format_shortest(p.u) << ' ' << format_shortest(p.v) << '\n';
            } else {
                std::snprintf(b, sizeof b, "%.*f %.*f", pixel_decimals, p.u, pixel_decimals, p.v);
                os << b << '\n';
            }
        }
    }
}

}  // namespace zc
