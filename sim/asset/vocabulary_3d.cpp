#include "sim/asset/vocabulary_3d.h"

namespace relnav {

const Vocabulary& vocabulary_3d() {
  static const Vocabulary v{{"room", "shelf", "cabinet", "table", "bowl", "cup", "apple", "box",
                             "bottle", "book", "shoe"}};
  return v;
}

}  // namespace relnav
