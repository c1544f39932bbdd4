#include "bake/runtime/progress.h"

namespace aobake {

std::atomic<bool>& interruptFlag() {
  static std::atomic<bool> flag{false};
  return flag;
}

}  // namespace aobake
