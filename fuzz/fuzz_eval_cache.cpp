// Evaluation cache entries (eval_cache.h), read from the user's cache directory. The first byte
// picks what the rest is: 0, a whole entry file (the header checks); otherwise a payload wrapped in
// a valid header with its checksum, so that the payload reader itself is explored.
#include <string>

#include "fuzz_util.h"
#include "occamview/core/error.h"
#include "occamview/core/sha256.h"
#include "occamview/eval/eval_cache.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::string rest(reinterpret_cast<const char*>(data + 1), size - 1);
  const std::string descriptor = "fuzz descriptor\n";
  std::string entry;
  if (data[0] == 0) {
    entry = rest;
  } else {
    // A valid entry of an empty preparation gives the header layout; its payload is replaced.
    const std::string empty = occamview::encodeEvalPreparation(descriptor, occamview::EvalPreparation{});
    const std::size_t head = 16 + 4 + descriptor.size();
    entry = empty.substr(0, head);
    const std::uint64_t n = rest.size();
    entry.append(reinterpret_cast<const char*>(&n), sizeof n);
    const auto sum = occamview::Sha256().update(rest).digest();
    entry.append(reinterpret_cast<const char*>(sum.data()), sum.size());
    entry += rest;
  }
  try {
    occamview::decodeEvalPreparation(entry, descriptor);
  } catch (const occamview::Error&) {
  }
  return 0;
}
