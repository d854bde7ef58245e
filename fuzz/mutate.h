// Deterministic mutations for replaying a fuzz target without libFuzzer (the CI build, g++, no
// sanitizers): from each seed, `count` mutants by byte flips, inserts, deletions, truncation,
// duplication of a span and splicing with another seed, drawn from a fixed-seed generator.
// The same (seeds, count, seed) gives the same inputs on every machine.
#pragma once

#include <cstdint>
#include <cstdio>
#include <functional>
#include <random>
#include <string>
#include <vector>

namespace scat::fuzz {

inline std::vector<std::string> Mutants(const std::vector<std::string>& seeds, int count, uint32_t seed = 1) {
  std::mt19937 rng(seed);
  auto pick = [&](size_t n) { return n == 0 ? size_t{0} : std::uniform_int_distribution<size_t>(0, n - 1)(rng); };
  std::vector<std::string> out;
  for (const auto& s : seeds) {
    for (int i = 0; i < count; ++i) {
      std::string m = s;
      const int edits = 1 + static_cast<int>(pick(4));
      for (int e = 0; e < edits; ++e) {
        switch (pick(6)) {
          case 0:  // flip bits of one byte
            if (!m.empty()) m[pick(m.size())] ^= static_cast<char>(1 + pick(255));
            break;
          case 1:  // insert a byte (often a digit, a separator or a sign)
            m.insert(m.begin() + static_cast<std::ptrdiff_t>(pick(m.size() + 1)), "0123456789 \n-+.eE:/\x00\xff"[pick(20)]);
            break;
          case 2:  // delete a span
            if (!m.empty()) {
              const size_t at = pick(m.size());
              m.erase(at, 1 + pick(std::min<size_t>(16, m.size() - at)));
            }
            break;
          case 3:  // truncate
            m.resize(pick(m.size() + 1));
            break;
          case 4:  // duplicate a span
            if (!m.empty()) {
              const size_t at = pick(m.size()), len = 1 + pick(std::min<size_t>(64, m.size() - at));
              m.insert(at, m.substr(at, len));
            }
            break;
          default:  // splice with another seed
            if (!seeds.empty()) {
              const std::string& o = seeds[pick(seeds.size())];
              m = m.substr(0, pick(m.size() + 1)) + o.substr(pick(o.size() + 1));
            }
        }
      }
      out.push_back(std::move(m));
    }
  }
  return out;
}

// A replay of a fuzz target over Mutants(seeds, count): how many inputs ran, how many the
// target returned non-zero for (it aborts on a property violation, so that is 0 unless it
// reports otherwise), and how many `accepted` says still parse or decode (a share strictly
// between 0 and total shows the mutants reach both the success and the error paths).
struct ReplayCounts {
  int total = 0, failed = 0, accepted = 0;
};

inline ReplayCounts Replay(const std::vector<std::string>& seeds, int count,
                           const std::function<int(const uint8_t*, size_t)>& target,
                           const std::function<bool(const std::string&)>& accepted) {
  ReplayCounts r;
  for (const auto& input : Mutants(seeds, count)) {
    r.failed += target(reinterpret_cast<const uint8_t*>(input.data()), input.size()) != 0;
    r.accepted += accepted(input);
    ++r.total;
  }
  std::printf("%d mutants, %d accepted, %d failed\n", r.total, r.accepted, r.failed);
  return r;
}

}  // namespace scat::fuzz
