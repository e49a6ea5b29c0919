#pragma once
// Surveys that outlast the process: every kSurveyFlushInterval the server
// writes what each survey took in since the last flush (and drops the
// checkpoints of the surveys that ended) in ONE store transaction, on the
// admin pool; at start-up it loads the checkpoints back into the registry,
// not attached to any session, so the owner's next survey session carries
// on. A kill -9 costs at most the input of one interval plus one flush
// (about 0.5 s at the default); SQLite's transaction makes a flush whole or
// absent, never half-written.
//
// An admin request that ends a survey (finish --upload, discard) flushes
// right after, so its checkpoint is gone before the reply: a restart does
// not bring back an uploaded survey (unless the server dies between the
// map's commit and the drop's, which leaves the survey to be discarded).
//
// Thread safety: flush() and restore() may be called from any thread; one
// flush runs at a time (a mutex), so the rows of a survey are written in
// order.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "core/expected.h"
#include "server/map_registry.h"
#include "server/metrics.h"
#include "server/survey_registry.h"

namespace vlp::server {

// Half the loss bound of a crash (1 s), so that a flush that takes a while
// still keeps within it.
inline constexpr std::chrono::milliseconds kSurveyFlushInterval{500};

struct SurveyFlushStats {
  std::size_t surveys = 0;  // with rows written
  std::size_t poses = 0;
  std::size_t frames = 0;
  std::size_t dropped = 0;  // checkpoints of ended surveys removed
};

struct SurveyRestoreStats {
  std::size_t restored = 0;
  std::size_t expired = 0;  // idle past the timeout while the server was down: dropped
  std::vector<std::string> refused;  // checkpoints left in the store, and why
};

class SurveyCheckpointer {
 public:
  SurveyCheckpointer(SurveyRegistry& surveys, MapRegistry& maps, Metrics& metrics)
      : surveys_(surveys), maps_(maps), metrics_(metrics) {}

  // Writes and drops; on an error nothing is forgotten, so the next flush
  // writes it all again.
  Expected<SurveyFlushStats> flush();
  // Loads every checkpoint into the registry (start-up, before the first
  // session). Those idle for at least idle_ns at now_unix_ns are dropped
  // instead; those that cannot be rebuilt are left and named.
  Expected<SurveyRestoreStats> restore(std::int64_t now_unix_ns, std::int64_t idle_ns);

 private:
  SurveyRegistry& surveys_;
  MapRegistry& maps_;
  Metrics& metrics_;
  std::mutex flush_mutex_;
};

}  // namespace vlp::server
