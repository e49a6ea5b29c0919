#include "server/survey_budget.h"

#include <string>

namespace vlp::server {

Status SurveyBudget::reserve(std::uint64_t survey_bytes, std::uint64_t bytes) {
  if (survey_bytes + bytes > per_survey_bytes_) {
    return make_error(ErrorCode::kLimitExceeded,
                      "the survey holds " + std::to_string(survey_bytes) + " bytes and " + std::to_string(bytes) +
                          " more would pass its cap of " + std::to_string(per_survey_bytes_) +
                          " bytes (survey_max_bytes); finish it, or discard it and drive a smaller one");
  }
  std::uint64_t used = used_.load(std::memory_order_relaxed);
  do {
    if (used + bytes > total_bytes_) {
      return make_error(ErrorCode::kLimitExceeded,
                        "all surveys together hold " + std::to_string(used) + " bytes and " + std::to_string(bytes) +
                            " more would pass the server's survey memory budget of " + std::to_string(total_bytes_) +
                            " bytes (survey_memory_budget_bytes); finish or discard a survey");
    }
  } while (!used_.compare_exchange_weak(used, used + bytes, std::memory_order_relaxed));
  return Status::Ok();
}

void SurveyBudget::release(std::uint64_t bytes) { used_.fetch_sub(bytes, std::memory_order_relaxed); }

}  // namespace vlp::server
