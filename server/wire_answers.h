#pragma once
// The session's edge, outbound: a pipeline's answers (server/pipeline_answers.h)
// -> wire messages, encoded on the calling worker thread and handed to the
// session's ReplySink, with the server's metrics counted on the way.
//
// Thread safety: every member is safe from any thread (encoding is pure,
// ReplySink::deliver and the metrics are thread-safe).

#include <memory>

#include "server/metrics.h"
#include "server/pipeline_answers.h"
#include "server/reply_sink.h"

namespace vlp::server {

class WireAnswers final : public AnswerSink {
 public:
  WireAnswers(std::weak_ptr<ReplySink> sink, Metrics& metrics) : sink_(std::move(sink)), metrics_(metrics) {}

  void position(const PositionAnswer& answer) override;
  void no_fix(const NoFixAnswer& answer) override;
  void refuse(const InputRefusal& refusal) override;

 private:
  void send(std::vector<std::uint8_t> encoded);

  std::weak_ptr<ReplySink> sink_;
  Metrics& metrics_;
};

}  // namespace vlp::server
