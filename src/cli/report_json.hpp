// JSON and text renderings of evaluation results, shared by `eval`, `run` and `bench`.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "tiro/eval/metrics.hpp"

namespace tiro::cli {

/// NaN becomes null (JSON has no NaN).
nlohmann::json number_or_null(double v);
nlohmann::json eval_to_json(const eval::EvalResult& r, const eval::EvalOptions& opt);
std::string format_eval_table(const eval::EvalResult& r, const eval::EvalOptions& opt);

}  // namespace tiro::cli
