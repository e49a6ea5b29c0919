#include "core/detection.h"

namespace vlp {

const char* to_string(LightKind kind) {
  switch (kind) {
    case LightKind::kModulated: return "modulated";
    case LightKind::kUnmodulated: return "unmodulated";
    case LightKind::kCutOff: return "cut_off";
    case LightKind::kTooSmall: return "too_small";
  }
  return "unknown";
}

}  // namespace vlp
