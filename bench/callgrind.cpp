// Reading callgrind's output: the collected instruction total, self cost per
// function, and, with --dump-instr=yes and the program's disassembly, the
// floating-point operations actually executed (each executed instruction's
// count times the flops its mnemonic performs). The flop count is therefore
// measured, not estimated: it is what the compiled code did on this problem.
#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <unordered_map>

#include "bench.hpp"

namespace zb {

namespace {

// Flops of one x86-64 instruction (AT&T mnemonic, operands): scalar and packed
// SSE/AVX arithmetic in single and double precision; 0 for everything else
// (moves, compares, min/max, sign tricks with and/xor are not flops).
int flops_of(const std::string &mn, const std::string &ops) {
    std::string m = mn;
    if (m.size() > 1 && m[0] == 'v') m = m.substr(1);
    static const char *arith[] = {"add", "sub", "mul", "div", "sqrt"};
    bool fma = m.rfind("fmadd", 0) == 0 || m.rfind("fmsub", 0) == 0 || m.rfind("fnmadd", 0) == 0 ||
               m.rfind("fnmsub", 0) == 0;
    bool ar = false;
    for (const char *a : arith)
        if (m.rfind(a, 0) == 0) ar = true;
    if (!ar && !fma) return 0;
    auto ends = [&](const char *s) {
        std::string t(s);
        return m.size() >= t.size() && m.compare(m.size() - t.size(), t.size(), t) == 0;
    };
    int lanes = 0;
    bool ymm = ops.find("%ymm") != std::string::npos, zmm = ops.find("%zmm") != std::string::npos;
    if (ends("sd") || ends("ss")) {
        lanes = 1;
    } else if (ends("pd")) {
        lanes = zmm ? 8 : ymm ? 4 : 2;
    } else if (ends("ps")) {
        lanes = zmm ? 16 : ymm ? 8 : 4;
    } else {
        return 0;  // integer add/sub/mul ("add", "addq", "imul", ...)
    }
    // "addsubpd" etc. are still one op per lane; "subsd" must not match "sub" + integer forms
    std::string base = m.substr(0, m.size() - 2);
    static const char *ok[] = {"add", "sub", "mul", "div", "sqrt", "addsub"};
    bool known = fma;
    for (const char *a : ok)
        if (base == a) known = true;
    if (fma) {
        // fmadd132sd, fmadd213pd, ...: strip the digits
        return 2 * lanes;
    }
    return known ? lanes : 0;
}

// Position parsing with callgrind's subposition compression.
bool parse_pos(const std::string &tok, unsigned long long *cur) {
    if (tok.empty()) return false;
    if (tok == "*") return true;
    if (tok[0] == '+' || tok[0] == '-') {
        unsigned long long d = std::strtoull(tok.c_str() + 1, nullptr, 0);
        *cur = tok[0] == '+' ? *cur + d : *cur - d;
        return true;
    }
    if ((tok[0] >= '0' && tok[0] <= '9')) {
        *cur = std::strtoull(tok.c_str(), nullptr, 0);
        return true;
    }
    return false;
}

std::string compressed_name(const std::string &rest, std::unordered_map<std::string, std::string> *table) {
    // "(id) name" defines, "(id)" refers, "name" is plain
    if (!rest.empty() && rest[0] == '(') {
        std::size_t close = rest.find(')');
        std::string id = rest.substr(0, close + 1);
        if (close + 1 < rest.size()) {
            std::string name = rest.substr(close + 2);
            (*table)[id] = name;
            return name;
        }
        auto it = table->find(id);
        return it == table->end() ? id : it->second;
    }
    return rest;
}

// Instruction address -> (mnemonic, operands), from `objdump -d`.
using Disassembly = std::unordered_map<unsigned long long, std::pair<std::string, std::string>>;

// The instructions of an `objdump -d` listing; empty if the file cannot be read.
Disassembly read_objdump(const std::string &path) {
    Disassembly insn;
    std::ifstream d(path);
    std::string line;
    while (std::getline(d, line)) {
        // "  4012a0:\tmulsd  %xmm1,%xmm0"
        std::size_t colon = line.find(":\t");
        if (colon == std::string::npos) continue;
        std::string a = line.substr(0, colon);
        std::size_t s = a.find_first_not_of(' ');
        if (s == std::string::npos) continue;
        a = a.substr(s);
        if (a.find_first_not_of("0123456789abcdef") != std::string::npos) continue;
        std::string rest = line.substr(colon + 2);
        std::istringstream rs(rest);
        std::string mn, ops;
        rs >> mn;
        std::getline(rs, ops);
        insn[std::strtoull(a.c_str(), nullptr, 16)] = {mn, ops};
    }
    return insn;
}

// The state of reading one callgrind output, line by line, into *p.
struct CgReader {
    const Disassembly &insn;
    CallgrindProfile *p;
    std::unordered_map<std::string, std::string> fn_names, other_names;
    std::map<std::string, CallgrindFunction> fns;
    std::string fn = "?";
    int npos = 1;
    std::vector<unsigned long long> cur = std::vector<unsigned long long>(2, 0);
    bool skip_next = false;

    CgReader(const Disassembly &d, CallgrindProfile *prof) : insn(d), p(prof) {}

    // A header or specification line (positions, totals, fn=, cfn=, calls=,
    // other name definitions): true if line was one, else it is a cost line.
    bool spec_line(const std::string &line) {
        if (line.rfind("positions:", 0) == 0) {
            npos = line.find("line") != std::string::npos && line.find("instr") != std::string::npos ? 2 : 1;
            p->instr_level = line.find("instr") != std::string::npos;
            return true;
        }
        if (line.rfind("totals:", 0) == 0 || line.rfind("summary:", 0) == 0) {
            p->total_ir = std::strtoull(line.c_str() + line.find(':') + 1, nullptr, 10);
            return true;
        }
        if (line.rfind("fn=", 0) == 0) {
            fn = compressed_name(line.substr(3), &fn_names);
            return true;
        }
        if (line.rfind("cfn=", 0) == 0) {
            compressed_name(line.substr(4), &fn_names);  // defines names too
            return true;
        }
        if (line.rfind("calls=", 0) == 0) {
            skip_next = true;  // the next cost line is the call's inclusive cost
            return true;
        }
        char c = line[0];
        bool cost = (c >= '0' && c <= '9') || c == '+' || c == '-' || c == '*';
        if (cost) return false;
        if (line.find('=') != std::string::npos) {
            std::size_t eq = line.find('=');
            compressed_name(line.substr(eq + 1), &other_names);
        }
        return true;
    }

    // A cost line: positions, then Ir; self cost of fn (and its flops), or
    // after calls= the inclusive cost of the call fn makes.
    void cost_line(const std::string &line) {
        std::istringstream ls(line);
        std::vector<std::string> tok;
        std::string t;
        while (ls >> t) tok.push_back(t);
        if (static_cast<int>(tok.size()) < npos) return;
        for (int i = 0; i < npos; ++i) parse_pos(tok[i], &cur[i]);
        unsigned long long ir = static_cast<int>(tok.size()) > npos ? std::strtoull(tok[npos].c_str(), nullptr, 10) : 0;
        if (skip_next) {  // inclusive cost of a call made by fn
            skip_next = false;
            fns[fn].name = fn;
            fns[fn].call_ir += ir;
            return;
        }
        CallgrindFunction &cf = fns[fn];
        cf.name = fn;
        cf.self_ir += ir;
        if (p->have_flops && p->instr_level) {
            auto it = insn.find(cur[0]);
            if (it != insn.end()) {
                // the count of a cost line is Ir: executions of that one instruction
                unsigned long long fl = ir * static_cast<unsigned long long>(flops_of(it->second.first, it->second.second));
                cf.flops += fl;
                p->total_flops += fl;
            }
        }
    }
};

}  // namespace

CallgrindProfile read_callgrind(const std::string &out_path, const std::string &objdump_path) {
    CallgrindProfile p;
    std::ifstream f(out_path);
    if (!f) return p;
    Disassembly insn;
    if (!objdump_path.empty()) {
        insn = read_objdump(objdump_path);
        p.have_flops = !insn.empty();
    }
    CgReader rd(insn, &p);
    std::string line;
    while (std::getline(f, line)) {
        if (line.empty()) continue;
        if (!rd.spec_line(line)) rd.cost_line(line);
    }
    for (auto &kv : rd.fns) p.functions.push_back(kv.second);
    std::sort(p.functions.begin(), p.functions.end(),
              [](const CallgrindFunction &a, const CallgrindFunction &b) { return a.self_ir > b.self_ir; });
    p.ok = p.total_ir > 0;
    return p;
}

}  // namespace zb
