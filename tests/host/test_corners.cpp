// Unit tests of the corner-file parser (host_tools/corners.cpp), over memory
// buffers: every refusal names the right line, boundaries of each documented
// range on both sides, output untouched on failure, write/parse round trip,
// random corruption of a valid file (no crash; whatever is accepted obeys
// the format's invariants), and the incremental parser (CornerParser) giving
// the one-shot result whatever the pieces it is fed in.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "corners.hpp"
#include "expect.hpp"

namespace {

const std::string kHead = "image_size 640 480\n";

struct Case {
    const char *name;
    std::string text;
    std::size_t line;     // expected error line (0 = whole file)
    const char *message;  // expected substring of the message
};

std::string repeat(char c, std::size_t n) { return std::string(n, c); }

std::vector<Case> refusals() {
    std::string p = "a 0 0 10 10\n";
    return {
        {"empty file", "", 0, "no 'image_size"},
        {"only comments", "# nothing\n\n", 0, "no 'image_size"},
        {"no points", kHead, 0, "no points"},
        {"point before image_size", p + kHead, 1, "before the image_size"},
        {"missing image_size", "# c\n" + p, 2, "before the image_size"},
        {"image_size twice", kHead + p + kHead, 3, "image_size"},
        {"image_size after points", kHead + p + "image_size 640 480\n", 3, "twice"},
        {"image_size zero", "image_size 0 480\n" + p, 1, "1..65535"},
        {"image_size negative", "image_size 640 -480\n" + p, 1, "1..65535"},
        {"image_size too large", "image_size 65536 480\n" + p, 1, "1..65535"},
        {"image_size not integer", "image_size 640.0 480\n" + p, 1, "1..65535"},
        {"image_size truncated", "image_size 640\n" + p, 1, "1..65535"},
        {"image_size extra field", "image_size 640 480 3\n" + p, 1, "1..65535"},
        {"image_size nan", "image_size nan 480\n" + p, 1, "1..65535"},
        {"truncated point", kHead + p + "a 0 1 10\n", 3, "truncated line"},
        {"name only", kHead + "a\n", 2, "truncated line"},
        {"too many fields", kHead + "a 0 0 10 10 1\n", 2, "too many fields"},
        {"X not a number", kHead + "a x 0 10 10\n", 2, "not a number"},
        {"Y trailing junk", kHead + "a 0 1q 10 10\n", 2, "not a number"},
        {"u comma decimal", kHead + "a 0 0 10,5 10\n", 2, "not a number"},
        {"v hex", kHead + "a 0 0 10 0x10\n", 2, "not a number"},
        {"double sign", kHead + "a 0 0 --1 10\n", 2, "not a number"},
        {"lone dot", kHead + "a 0 0 . 10\n", 2, "not a number"},
        {"exponent only", kHead + "a 0 0 1e 10\n", 2, "not a number"},
        {"NaN u", kHead + "a 0 0 nan 10\n", 2, "not finite"},
        {"NaN capital", kHead + "a 0 0 NaN 10\n", 2, "not finite"},
        {"Inf X", kHead + "a inf 0 10 10\n", 2, "not finite"},
        {"-Inf Y", kHead + "a 0 -infinity 10 10\n", 2, "not finite"},
        {"overflow", kHead + "a 1e400 0 10 10\n", 2, "out of the range"},
        {"underflow", kHead + "a 1e-400 0 10 10\n", 2, "out of the range"},
        {"X too large", kHead + "a 1000000.5 0 10 10\n", 2, "|X|,|Y| <= 1e6"},
        {"Y too negative", kHead + "a 0 -2e6 10 10\n", 2, "|X|,|Y| <= 1e6"},
        {"u below -0.5", kHead + "a 0 0 -0.5000001 10\n", 2, "outside the image"},
        {"u above W-0.5", kHead + "a 0 0 639.5000001 10\n", 2, "outside the image"},
        {"v below -0.5", kHead + "a 0 0 10 -0.51\n", 2, "outside the image"},
        {"v above H-0.5", kHead + "a 0 0 10 480\n", 2, "outside the image"},
        {"view split in two blocks", kHead + "a 0 0 1 1\nb 0 0 1 1\na 1 0 2 1\n", 4, "is split"},
        {"bad name char", kHead + "a*b 0 0 10 10\n", 2, "bad view name"},
        {"name too long", kHead + repeat('n', 256) + " 0 0 10 10\n", 2, "bad view name"},
        {"line too long", kHead + "a 0 0 10 10" + repeat(' ', 1014) + "\n", 2, "longer than 1024"},
        {"very long line", kHead + repeat('1', 100000), 2, "longer than 1024"},
        {"NUL byte", kHead + std::string("a 0 0 1\0 1\n", 11), 2, "invalid byte 0x00"},
        {"control char", kHead + "a 0 0 1\x01 1\n", 2, "invalid byte 0x01"},
        {"high byte in a point line", kHead + "a\xc3\xa9 0 0 1 1\n", 2, "invalid byte 0xc3"},
        {"CR ends a line (old Mac)", kHead + "a 0 0\r1 1\n", 2, "truncated line"},
        {"error line counted in CR lines", "# c\rimage_size 640 480\ra 0 0 1 1\ra 0 0 x 1\r", 4, "not a number"},
        {"error line counted in mixed line ends", "# c\r\n\r\nimage_size 640 480\na x 0 1 1", 4, "not a number"},
        {"CR CR LF is two line ends", "image_size 640 480\r\r\na 0 0 1\n", 3, "truncated line"},
        {"PNG header", "\x89PNG\r\n\x1a\n", 1, "invalid byte 0x89"},
        {"NUL named as binary data", kHead + std::string("a\0", 2), 2, "a NUL byte: binary data"},
        {"long binary line named as binary data", std::string(5000, '\0'), 1,
         "invalid byte 0x00 at column 1 (a NUL byte"},
        {"long line of binary after text", kHead + "a 0 0 1 1" + std::string(3000, '\x01'), 2,
         "invalid byte 0x01 at column 10"},
    };
}

void test_refusals() {
    for (const Case &c : refusals()) {
        zc::CornerSet out;
        out.width = 7;  // sentinel: must stay untouched
        zc::ParseError err;
        bool ok = zc::parse_corners(c.text.data(), c.text.size(), &out, &err);
        expect(!ok, std::string(c.name) + ": refused");
        expect(err.line == c.line, std::string(c.name) + ": line " + std::to_string(err.line) + ", expected " +
                                       std::to_string(c.line) + " (" + err.message + ")");
        expect(err.message.find(c.message) != std::string::npos,
               std::string(c.name) + ": message '" + err.message + "' lacks '" + c.message + "'");
        expect(out.width == 7 && out.views.empty(), std::string(c.name) + ": output untouched");
    }
}

bool parses(const std::string &t, zc::CornerSet *out = nullptr) {
    zc::CornerSet tmp;
    zc::ParseError err;
    bool ok = zc::parse_corners(t.data(), t.size(), out ? out : &tmp, &err);
    if (!ok) std::printf("  (refused: line %zu: %s)\n", err.line, err.message.c_str());
    return ok;
}

void test_accepted() {
    zc::CornerSet s;
    expect(parses("# c\r\n\r\n  \t\nimage_size 640 480\r\n  # indented comment\na\t0 0 10 10\r\na 1 0 11 10", &s),
           "CRLF, blank lines, tabs, indented comment, no final newline");
    expect(s.width == 640 && s.height == 480 && s.views.size() == 1 && s.views[0].points.size() == 2,
           "content of the CRLF file");
    expect(s.views[0].first_line == 6, "first_line of the view");
    expect(parses(kHead + "# caf\xc3\xa9 \xe2\x80\x94 UTF-8 in a comment\na 0 0 1 1\n"), "UTF-8 in a comment");
    expect(parses(kHead + "a +1 -0 -0.5 -0.5\na 0 1e0 639.5 479.5\n"), "boundaries of u, v; '+' sign, -0");
    expect(parses(kHead + "a 1e6 -1e6 1 1\n"), "|X| = 1e6 exactly");
    expect(parses("image_size 1 1\na 0 0 0 0\n"), "image_size 1 1");
    expect(parses("image_size 65535 65535\na 0 0 65534.5 0\n"), "image_size 65535 65535");
    expect(parses(kHead + repeat('n', 255) + " 0 0 10 10\n"), "name of 255 characters");
    expect(parses(kHead + "a 0 0 10 10" + repeat(' ', 1013) + "\n"), "line of exactly 1024 characters");
    expect(parses(kHead + "a 0 0 10 10" + repeat(' ', 1013) + "\r\n"), "1024 characters plus CRLF");
    expect(parses(kHead + "dir/left-01_a.b.jpg 0 0 1 1\n"), "name with / - _ .");
    expect(parses(kHead + "a 0 0 1 1\n"), "a view of one point (the library judges counts)");
    expect(parses(kHead + "a 0 0 1 1\na 0 0 1 1\n"), "duplicate points (the library judges them)");
    zc::CornerSet cr;
    expect(parses("# old Mac\rimage_size 640 480\ra 0 0 10 10\ra 1 0 11 10\r", &cr) && cr.views.size() == 1 &&
               cr.views[0].points.size() == 2 && cr.views[0].first_line == 3,
           "CR-only line ends (old Mac), first_line counted in CR lines");
    zc::CornerSet mixed;
    expect(parses("# c\r\nimage_size 640 480\ra 0 0 10 10\na 1 0 11 10\r\n\r\rb 0 0 1 1", &mixed) &&
               mixed.views.size() == 2 && mixed.views[1].first_line == 7,
           "LF, CRLF and CR mixed in one file; blank lines between");
    expect(parses(kHead + "a 0 0 10 10" + repeat(' ', 1013) + "\r"), "1024 characters plus CR");
    zc::CornerSet two;
    expect(parses(kHead + "a 0 0 1 1\nb 0 0 1 1\nb 1 0 2 1\n", &two) && two.views.size() == 2 &&
               two.views[1].points.size() == 2,
           "two views");
}

void test_point_limits() {
    std::string t = kHead;
    for (std::size_t i = 0; i < zc::kMaxPointsPerView; ++i) t += "a 0 0 1 1\n";
    expect(parses(t), "65535 points in one view");
    t += "a 0 0 1 1\n";
    zc::CornerSet s;
    zc::ParseError err;
    expect(!zc::parse_corners(t.data(), t.size(), &s, &err) && err.line == zc::kMaxPointsPerView + 2 &&
               err.message.find("65535 points") != std::string::npos,
           "65536 points in one view refused at the line of the 65536th");
}

void test_round_trip() {
    zc::CornerSet s;
    s.width = 1280;
    s.height = 1024;
    std::mt19937_64 g(7);
    std::uniform_real_distribution<double> U(-0.5, 1023.5), B(-1e6, 1e6);
    for (int v = 0; v < 5; ++v) {
        zc::CornerView cv;
        cv.name = "v" + std::to_string(v);
        for (int k = 0; k < 30; ++k) cv.points.push_back({B(g), B(g), U(g), U(g)});
        s.views.push_back(cv);
    }
    std::ostringstream os;
    zc::write_corners(os, s, {"round trip", "second comment"}, -1);
    zc::CornerSet r;
    std::string t = os.str();
    expect(parses(t, &r), "round trip parses");
    bool same = r.width == s.width && r.height == s.height && r.views.size() == s.views.size();
    for (std::size_t v = 0; same && v < s.views.size(); ++v) {
        same = r.views[v].name == s.views[v].name && r.views[v].points.size() == s.views[v].points.size();
        for (std::size_t k = 0; same && k < s.views[v].points.size(); ++k) {
            const zc::CornerPoint &a = s.views[v].points[k], &b = r.views[v].points[k];
            same = a.X == b.X && a.Y == b.Y && a.u == b.u && a.v == b.v;
        }
    }
    expect(same, "round trip with shortest formatting is exact");
    std::ostringstream o6;
    zc::write_corners(o6, s, {}, 6);
    expect(parses(o6.str()), "6-decimal output parses");
}

// Random corruption: flip, insert or delete bytes of a valid file. Nothing
// may crash, and an accepted file must satisfy every documented range.
void test_corruption() {
    std::string base = "# fuzz seed\nimage_size 640 480\n";
    for (int v = 0; v < 3; ++v)
        for (int k = 0; k < 6; ++k) base += "view" + std::to_string(v) + " " + std::to_string(k) + " 0.5 " +
                                            std::to_string(100 + 10 * k) + ".25 " + std::to_string(200 + v) + ".75\n";
    std::mt19937_64 g(12345);
    int accepted = 0;
    for (int it = 0; it < 20000; ++it) {
        std::string t = base;
        int edits = 1 + static_cast<int>(g() % 4);
        for (int e = 0; e < edits; ++e) {
            std::size_t pos = g() % (t.size() + 1);
            char c = static_cast<char>(g() & 0xff);
            switch (g() % 3) {
            case 0: if (pos < t.size()) t[pos] = c; break;
            case 1: t.insert(t.begin() + static_cast<long>(pos), c); break;
            default: if (pos < t.size()) t.erase(pos, 1); break;
            }
        }
        zc::CornerSet s;
        zc::ParseError err;
        if (!zc::parse_corners(t.data(), t.size(), &s, &err)) {
            if (err.message.empty()) {
                expect(false, "refusal without a message");
                return;
            }
            continue;
        }
        ++accepted;
        bool good = s.width >= 1 && s.width <= 65535 && s.height >= 1 && s.height <= 65535 && !s.views.empty();
        std::set<std::string> names;
        for (const zc::CornerView &v : s.views) {
            good = good && zc::valid_view_name(v.name) && names.insert(v.name).second && !v.points.empty();
            for (const zc::CornerPoint &p : v.points)
                good = good && std::isfinite(p.X) && std::isfinite(p.Y) && std::fabs(p.X) <= 1e6 &&
                       std::fabs(p.Y) <= 1e6 && p.u >= -0.5 && p.u <= s.width - 0.5 && p.v >= -0.5 &&
                       p.v <= s.height - 0.5;
        }
        if (!good) {
            expect(false, "accepted a corrupted file that breaks the format's ranges:\n" + t);
            return;
        }
    }
    expect(accepted > 0, "some corruptions stay valid (the generator is not trivially refusing)");
    std::printf("corruption: 20000 mutated files, %d accepted, all within the documented ranges\n", accepted);
}

struct Outcome {
    bool ok;
    zc::ParseError err;
    zc::CornerSet set;
};

Outcome one_shot(const std::string &t) {
    Outcome o;
    o.ok = zc::parse_corners(t.data(), t.size(), &o.set, &o.err);
    return o;
}

// Feed t in pieces of the given sizes (cycled), as a stream reader would.
Outcome in_pieces(const std::string &t, const std::vector<std::size_t> &sizes) {
    Outcome o;
    zc::CornerParser p;
    bool ok = true;
    for (std::size_t i = 0, k = 0; ok && i < t.size(); ++k) {
        std::size_t n = std::min(sizes[k % sizes.size()], t.size() - i);
        ok = p.feed(t.data() + i, n);
        i += n;
    }
    o.ok = ok && p.finish(&o.set);
    o.err = p.error();
    return o;
}

bool same_outcome(const Outcome &a, const Outcome &b) {
    if (a.ok != b.ok) return false;
    if (!a.ok) return a.err.line == b.err.line && a.err.message == b.err.message;
    if (a.set.width != b.set.width || a.set.height != b.set.height || a.set.views.size() != b.set.views.size())
        return false;
    for (std::size_t v = 0; v < a.set.views.size(); ++v) {
        const zc::CornerView &x = a.set.views[v], &y = b.set.views[v];
        if (x.name != y.name || x.first_line != y.first_line || x.points.size() != y.points.size()) return false;
        for (std::size_t k = 0; k < x.points.size(); ++k)
            if (x.points[k].u != y.points[k].u || x.points[k].X != y.points[k].X) return false;
    }
    return true;
}

// Every refusal and a few accepted files, split at every position into two
// pieces, and into pieces of 1, 2, 3 and 7 bytes: the same outcome as one shot
// (a "\r\n" split between two pieces is one line end, not two).
void test_pieces() {
    std::vector<std::string> texts;
    for (const Case &c : refusals()) texts.push_back(c.text);
    texts.push_back("# c\r\n\r\n  \t\nimage_size 640 480\r\n  # x\na\t0 0 10 10\r\na 1 0 11 10");
    texts.push_back("image_size 640 480\ra 0 0 10 10\r\rb 0 0 1 1\r\n");
    texts.push_back(kHead + "a 0 0 10 10" + repeat(' ', 1013) + "\r\nb 0 0 1 1\n");
    int mismatches = 0, runs = 0;
    for (const std::string &t : texts) {
        Outcome whole = one_shot(t);
        std::vector<std::vector<std::size_t>> plans = {{1}, {2}, {3}, {7}, {1, 1024, 2}};
        for (std::size_t cut = 1; cut < t.size() && t.size() < 4096; ++cut) plans.push_back({cut, t.size()});
        for (const auto &plan : plans) {
            ++runs;
            if (!same_outcome(whole, in_pieces(t, plan)) && mismatches++ < 5)
                expect(false, "pieces of " + std::to_string(plan[0]) + " bytes differ from one shot on: " +
                                  t.substr(0, 60));
        }
    }
    expect(mismatches == 0, std::to_string(mismatches) + " of " + std::to_string(runs) + " piecewise parses differ");
}

// The incremental parser judges a line as soon as it can: an over-long line
// or a NUL stops feed() at once, without the rest of the line (or stream).
void test_stops_early() {
    zc::CornerParser p;
    std::string zeros(4096, '\0');
    expect(!p.feed(zeros.data(), zeros.size()), "a piece of NUL bytes is refused by feed() itself");
    expect(p.error().line == 1 && p.error().message.find("NUL") != std::string::npos,
           "NUL stream: line 1, NUL named (" + p.error().message + ")");
    expect(!p.feed("image_size 640 480\n", 19), "feed() after a refusal keeps refusing");
    zc::CornerSet s;
    s.width = 7;
    expect(!p.finish(&s) && s.width == 7, "finish() after a refusal refuses, output untouched");
    zc::CornerParser q;
    std::string longline(1025, 'x');
    expect(!q.feed(longline.data(), longline.size()) && q.error().line == 1 &&
               q.error().message.find("longer than 1024") != std::string::npos,
           "1025 characters without a line end: refused by feed()");
    zc::CornerParser r;
    std::string ok1024(1024, ' ');
    expect(r.feed(ok1024.data(), ok1024.size()) && r.feed("\r", 1) && r.feed("\n", 1) && r.error().line == 0,
           "1024 characters, then CR and LF in separate pieces: accepted so far");
}

}  // namespace

int main() {
    test_refusals();
    test_accepted();
    test_point_limits();
    test_round_trip();
    test_corruption();
    test_pieces();
    test_stops_early();
    std::printf("test_corners: %d checks, %d failed (%zu refusal cases)\n", checks, failures, refusals().size());
    return failures == 0 ? 0 : 1;
}
