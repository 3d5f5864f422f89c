// fuzz_corners.cpp - libFuzzer harness for the corner-file parser
// (host_tools/corners.{hpp,cpp}, zc::parse_corners over a memory buffer).
//
// Checked, besides the sanitizers:
//  - on failure: *out untouched, the error has a message, and its line is 0
//    (whole file) or a line of the input;
//  - on success: the image size and every view and point obey the limits in
//    corners.hpp (names, counts, finite coordinates, board and pixel ranges),
//    and no view name appears twice;
//  - writing the parsed set back with write_corners(..., pixel_decimals = -1)
//    (shortest round-trip numbers) and parsing that gives the same set.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <sstream>
#include <string>

#include "corners.hpp"

namespace {

[[noreturn]] void violation(const char *what) {
    std::fprintf(stderr, "fuzz contract violation: %s\n", what);
    std::abort();
}

void check(bool ok, const char *what) {
    if (!ok) violation(what);
}

// Lines as parse_corners counts them: "\n", "\r\n" and a lone "\r" each end one.
std::size_t count_lines(const char *p, std::size_t n) {
    std::size_t lines = 0;
    for (std::size_t i = 0; i < n; ++i) {
        if (p[i] == '\r' && i + 1 < n && p[i + 1] == '\n') ++i;
        if (p[i] == '\n' || p[i] == '\r') ++lines;
    }
    return lines + 1;
}

void check_set(const zc::CornerSet &s) {
    check(s.width >= 1 && s.width <= zc::kMaxImageSide, "width out of range");
    check(s.height >= 1 && s.height <= zc::kMaxImageSide, "height out of range");
    check(!s.views.empty(), "accepted a file without views");
    check(s.views.size() <= zc::kMaxViews, "too many views");
    std::set<std::string> names;
    for (const zc::CornerView &v : s.views) {
        check(zc::valid_view_name(v.name), "accepted an invalid view name");
        check(names.insert(v.name).second, "a view name appears twice");
        check(!v.points.empty() && v.points.size() <= zc::kMaxPointsPerView, "view point count");
        check(v.first_line >= 1, "first_line not set");
        for (const zc::CornerPoint &p : v.points) {
            check(std::isfinite(p.X) && std::isfinite(p.Y) && std::isfinite(p.u) && std::isfinite(p.v),
                  "accepted a non-finite number");
            check(std::fabs(p.X) <= zc::kMaxBoardCoord && std::fabs(p.Y) <= zc::kMaxBoardCoord,
                  "accepted a board coordinate out of range");
            check(p.u >= -0.5 && p.u <= s.width - 0.5 && p.v >= -0.5 && p.v <= s.height - 0.5,
                  "accepted a pixel outside the image");
        }
    }
}

bool same_set(const zc::CornerSet &a, const zc::CornerSet &b) {
    if (a.width != b.width || a.height != b.height || a.views.size() != b.views.size()) return false;
    for (std::size_t i = 0; i < a.views.size(); ++i) {
        const zc::CornerView &x = a.views[i], &y = b.views[i];
        if (x.name != y.name || x.points.size() != y.points.size()) return false;
        for (std::size_t k = 0; k < x.points.size(); ++k) {
            const zc::CornerPoint &p = x.points[k], &q = y.points[k];
            // exact, and signed zeros alike (format_shortest keeps "-0")
            if (!(p.X == q.X && p.Y == q.Y && p.u == q.u && p.v == q.v)) return false;
            if (std::signbit(p.X) != std::signbit(q.X) || std::signbit(p.u) != std::signbit(q.u))
                return false;
        }
    }
    return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, std::size_t size) {
    const char *buf = reinterpret_cast<const char *>(data);
    zc::CornerSet out;
    out.width = -7;  // sentinel: untouched on failure
    zc::ParseError err;
    bool ok = zc::parse_corners(buf, size, &out, &err);
    if (!ok) {
        check(out.width == -7 && out.views.empty(), "output touched on failure");
        check(!err.message.empty(), "failure without a message");
        check(err.line <= count_lines(buf, size), "error line beyond the input");
        return 0;
    }
    check_set(out);

    std::ostringstream os;
    zc::write_corners(os, out, {"fuzz round trip"}, -1);
    const std::string text = os.str();
    zc::CornerSet again;
    zc::ParseError err2;
    if (!zc::parse_corners(text.data(), text.size(), &again, &err2)) {
        std::fprintf(stderr, "re-parse failed at line %zu: %s\n", err2.line, err2.message.c_str());
        violation("write_corners output does not parse");
    }
    check(same_set(out, again), "write_corners + parse_corners is not the identity");
    return 0;
}
