// Runs the fuzz target's entry point (tests/fuzz/fuzz_mcap_reader.cpp) over
// ~20,000 seeded random mutations of valid files, so the suite exercises it
// even where clang/libFuzzer is not used. The entry point aborts on any
// broken invariant; here it must simply return.
#include <gtest/gtest.h>

#include <chrono>
#include <random>

#include "log_test_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace armstack::log {
namespace {

using testing::Bytes;

std::vector<Bytes> seeds() {
  std::vector<Bytes> out;
  out.push_back(testing::make_sample({}, 3, 4, 24).bytes);
  out.push_back(testing::make_sample(testing::uncompressed(), 2, 3, 12).bytes);
  WriterOptions o = testing::uncompressed();
  o.repeat_schemas_per_chunk = true;
  Bytes with_metadata;
  {
    McapWriter w;
    w.open_memory(with_metadata, o);
    const auto ch = w.add_channel(0, "t", "cdr", {{"k", "v"}});
    w.write_metadata("m", {{"a", "b"}});
    const Bytes d(5, std::byte{3});
    w.write_message(ch, 1, 30, 30, d);
    w.flush_chunk();
    w.write_message(ch, 2, 10, 10, d);
    w.close();
  }
  out.push_back(with_metadata);
  // A killed writer's file (no summary).
  Bytes killed = out[0];
  killed.resize(killed.size() / 2);
  out.push_back(killed);
  return out;
}

void put_u64(Bytes& b, std::size_t at, std::uint64_t v) {
  for (std::size_t i = 0; i < 8 && at + i < b.size(); ++i) {
    b[at + i] = static_cast<std::byte>(v >> (8 * i));
  }
}

Bytes mutate(const Bytes& seed, std::mt19937_64& rng) {
  Bytes b = seed;
  const int edits = 1 + static_cast<int>(rng() % 4);
  for (int e = 0; e < edits && !b.empty(); ++e) {
    const std::size_t at = rng() % b.size();
    switch (rng() % 8) {
      case 0:
        b[at] ^= static_cast<std::byte>(1u << (rng() % 8));
        break;
      case 1:
        b[at] = static_cast<std::byte>(rng());
        break;
      case 2:
        b.resize(at);
        break;
      case 3: {  // interesting length values where a u64 may sit
        static const std::uint64_t values[] = {0,
                                               1,
                                               8,
                                               9,
                                               0xFFFFFFFFull,
                                               0xFFFFFFFFFFFFFFFFull,
                                               0x7FFFFFFFFFFFFFFFull,
                                               1ull << 32,
                                               1ull << 40};
        put_u64(b, at, values[rng() % std::size(values)]);
        break;
      }
      case 4:
        put_u64(b, at, b.size() - at + rng() % 3 - 1);
        break;
      case 5: {  // delete a range
        const std::size_t n = std::min<std::size_t>(b.size() - at, 1 + rng() % 32);
        b.erase(b.begin() + static_cast<std::ptrdiff_t>(at),
                b.begin() + static_cast<std::ptrdiff_t>(at + n));
        break;
      }
      case 6: {  // duplicate a range
        const std::size_t n = std::min<std::size_t>(b.size() - at, 1 + rng() % 64);
        Bytes copy(b.begin() + static_cast<std::ptrdiff_t>(at),
                   b.begin() + static_cast<std::ptrdiff_t>(at + n));
        b.insert(b.begin() + static_cast<std::ptrdiff_t>(rng() % b.size()), copy.begin(),
                 copy.end());
        break;
      }
      default:  // 32-bit string/array lengths
        for (std::size_t i = 0; i < 4 && at + i < b.size(); ++i) {
          b[at + i] = static_cast<std::byte>(rng() % 3 == 0 ? 0xFF : rng() % 64);
        }
        break;
    }
  }
  return b;
}

TEST(LogMcapFuzzCorpus, TwentyThousandMutationsNeverBreakAnInvariant) {
  const std::vector<Bytes> corpus = seeds();
  std::mt19937_64 rng(20240601);
  const auto start = std::chrono::steady_clock::now();
  for (const Bytes& s : corpus) {
    ASSERT_EQ(LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()), 0);
  }
  constexpr int kRuns = 20'000;
  for (int i = 0; i < kRuns; ++i) {
    const Bytes m = mutate(corpus[static_cast<std::size_t>(i) % corpus.size()], rng);
    ASSERT_EQ(LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(m.data()), m.size()), 0);
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("%d mutations in %.2f s\n", kRuns, s);
}

}  // namespace
}  // namespace armstack::log
