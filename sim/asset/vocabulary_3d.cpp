#include "sim/asset/vocabulary_3d.h"

namespace relnav {

const Vocabulary& vocabulary_3d() {
  static const Vocabulary v{{"room", "shelf", "cabinet", "table", "bowl", "cup", "apple", "box",
                             "bottle", "book", "shoe"}};
  return v;
}

const Vocabulary& vocabulary_home() {
  static const Vocabulary v = [] {
    Vocabulary all = vocabulary_3d();
    for (const char* c : {"counter", "bed", "sofa", "nightstand", "living_room", "kitchen", "bedroom", "bathroom",
                          "study", "corridor"})
      all.categories.push_back(c);
    return all;
  }();
  return v;
}

const Vocabulary& vocabulary_home_doorways() {
  static const Vocabulary v = [] {
    Vocabulary all = vocabulary_home();
    all.categories.push_back("doorway");
    return all;
  }();
  return v;
}

}  // namespace relnav
