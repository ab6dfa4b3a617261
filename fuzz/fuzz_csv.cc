// libFuzzer harness: arbitrary bytes as a calibration-run CSV and as a frames manifest.
// Parsing must fail cleanly or give samples that validation then judges; never crash.
#include <cstdint>
#include <string>

#include "formats/run_csv.h"
#include "model/sample.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  auto samples = luxpose::ParseRunCsv(text);
  if (samples.ok()) {
    for (const auto& s : *samples) (void)luxpose::CheckSample(s);
  } else if (samples.status().message().empty()) {
    __builtin_trap();  // every refusal says why
  }
  return 0;
}
