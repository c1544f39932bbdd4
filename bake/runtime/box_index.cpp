#include "bake/runtime/box_index.h"

#include <algorithm>

namespace aobake {

BoxIndex::BoxIndex(std::vector<Box3> boxes) : boxes_(std::move(boxes)) {
  order_.resize(boxes_.size());
  for (uint32_t i = 0; i < order_.size(); ++i) order_[i] = i;
  if (!boxes_.empty()) build(0, uint32_t(boxes_.size()));
}

uint32_t BoxIndex::build(uint32_t begin, uint32_t end) {
  uint32_t id = uint32_t(nodes_.size());
  nodes_.emplace_back();
  Box3 box;
  for (uint32_t i = begin; i < end; ++i) box.extend(boxes_[order_[i]].lo), box.extend(boxes_[order_[i]].hi);
  nodes_[id].box = box;
  if (end - begin <= 4) {
    nodes_[id].leaf = true;
    nodes_[id].left = begin, nodes_[id].right = end;
    return id;
  }
  glm::vec3 s = box.size();
  int axis = s.x >= s.y && s.x >= s.z ? 0 : (s.y >= s.z ? 1 : 2);
  uint32_t mid = begin + (end - begin) / 2;
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end, [&](uint32_t a, uint32_t b) {
    float ca = boxes_[a].lo[axis] + boxes_[a].hi[axis], cb = boxes_[b].lo[axis] + boxes_[b].hi[axis];
    return ca < cb || (ca == cb && a < b);
  });
  uint32_t l = build(begin, mid);
  uint32_t r = build(mid, end);
  nodes_[id].left = l, nodes_[id].right = r;
  return id;
}

std::vector<uint32_t> BoxIndex::overlapping(const Box3& q) const {
  std::vector<uint32_t> out;
  if (nodes_.empty()) return out;
  std::vector<uint32_t> stack{0};
  while (!stack.empty()) {
    const Node& n = nodes_[stack.back()];
    stack.pop_back();
    if (!n.box.overlaps(q)) continue;
    if (n.leaf) {
      for (uint32_t i = n.left; i < n.right; ++i)
        if (boxes_[order_[i]].overlaps(q)) out.push_back(order_[i]);
    } else {
      stack.push_back(n.left), stack.push_back(n.right);
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace aobake
