// A static bounding-volume hierarchy over axis-aligned boxes (the instances' world grid boxes): which
// boxes overlap a query box, in O(log n + k). Built by median splits on the longest axis.
#pragma once

#include <cstdint>
#include <vector>

#include "bake/runtime/block_mesh.h"

namespace aobake {

class BoxIndex {
 public:
  explicit BoxIndex(std::vector<Box3> boxes);
  // Indices of the boxes that overlap (or touch) q, ascending.
  std::vector<uint32_t> overlapping(const Box3& q) const;
  size_t size() const { return boxes_.size(); }

 private:
  struct Node {
    Box3 box;
    uint32_t left = 0, right = 0;  // children (inner) or [begin, end) into order_ (leaf)
    bool leaf = false;
  };
  uint32_t build(uint32_t begin, uint32_t end);
  std::vector<Box3> boxes_;
  std::vector<uint32_t> order_;
  std::vector<Node> nodes_;
};

}  // namespace aobake
