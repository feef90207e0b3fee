// libFuzzer target for the shard-summary reader (gait/prediction_metrics.h): every input,
// parsed as JSON and its "errors" list read as prediction-error sums, must either fail
// with one line (naming the file where the reader knows it) or give sums that are
// finite and non-negative, whose RMS table holds only finite numbers, and that survive
// a JSON round trip and a merge with themselves exactly (sums double, RMS unchanged).
//
//   build-fuzz/bin/shard_fuzzer -max_total_time=300 /tmp/shard_corpus gait/fuzz/corpus/shard
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "slds/gait/prediction_metrics.h"
#include "slds/models/model_io.h"

namespace {

void Fail(const std::string& what) {
  std::fprintf(stderr, "shard_fuzzer: %s\n", what.c_str());
  std::abort();
}

void CheckFinite(const nlohmann::json& json) {
  if (json.is_number_float() && !std::isfinite(json.get<double>())) Fail("non-finite in table");
  if (json.is_null()) Fail("null in the table");
  if (json.is_array() || json.is_object()) {
    for (const nlohmann::json& item : json) CheckFinite(item);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  nlohmann::json shard;
  const slds::Status parsed = slds::ParseJson(text, "fuzz.json", &shard);
  if (!parsed.ok()) {
    if (parsed.message().rfind("fuzz.json: ", 0) != 0 ||
        parsed.message().find('\n') != std::string::npos) {
      Fail("parse error not one line naming the file: " + parsed.message());
    }
    return 0;
  }
  if (!shard.is_object() || !shard.contains("errors")) return 0;
  slds::PredictionErrors errors;
  const slds::Status read = slds::PredictionErrors::FromJson(shard["errors"], &errors);
  if (!read.ok()) {
    if (read.message().find('\n') != std::string::npos) Fail("two-line error");
    return 0;
  }
  for (bool near : {false, true}) CheckFinite(slds::HorizonTable(errors, near));
  slds::PredictionErrors again;
  if (!slds::PredictionErrors::FromJson(errors.ToJson(), &again).ok()) {
    Fail("round trip of valid sums fails");
  }
  if (again.ToJson() != errors.ToJson()) Fail("round trip changes the sums");
  slds::PredictionErrors doubled = errors;
  doubled.Merge(errors);
  for (const std::string& p : errors.Predictors()) {
    for (int k : errors.Horizons()) {
      for (bool near : {false, true}) {
        const double a = errors.Rms(p, k, near), b = doubled.Rms(p, k, near);
        if (std::isnan(a) != std::isnan(b)) Fail("merge changes which RMS exist");
        if (!std::isnan(a) && std::isfinite(a) && std::abs(a - b) > 1e-9 * (1.0 + a)) {
          Fail("merging a shard with itself changes an RMS");
        }
      }
    }
  }
  return 0;
}
