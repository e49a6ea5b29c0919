#include "server/answer_handoff.h"

namespace vlp::server {

std::vector<AnswerHandoff::Bytes> AnswerHandoff::take() {
  std::vector<Bytes> taken;
  std::lock_guard lock(mutex_);
  if (writer_ == Writer::kIdle) writer_ = Writer::kBusy;
  taken.swap(handed_off_);
  return taken;
}

bool AnswerHandoff::open_direct() {
  std::lock_guard lock(mutex_);
  if (writer_ == Writer::kClosed || !handed_off_.empty()) return false;
  writer_ = Writer::kIdle;
  return true;
}

void AnswerHandoff::close() {
  std::lock_guard lock(mutex_);
  writer_ = Writer::kClosed;
  handed_off_.clear();
}

}  // namespace vlp::server
