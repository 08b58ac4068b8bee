#pragma once

// Graph nodes at addresses that follow the graph's own sequence of additions and removals.

#include <algorithm>
#include <cstddef>
#include <memory>
#include <vector>

namespace rl::slam {

// Ceres keeps each group of a ParameterBlockOrdering as a set ordered by address, and that
// order is the order of the Schur elimination and of the reduced system. With nodes on the
// heap the solve's rounding, and through it the association decisions, changed with unrelated
// allocations (the length of an output path). A slab hands out slots of one buffer reserved up
// front, reusing freed slots last-in first-out, so the relative order of the addresses depends
// only on the sequence of New and Delete calls. Beyond the reserved capacity, nodes come from
// the heap (correct, but their order is no longer reproducible).
template <typename Node>
class NodeSlab {
 public:
  explicit NodeSlab(size_t capacity) { slots_.reserve(capacity); }
  NodeSlab(const NodeSlab&) = delete;
  NodeSlab& operator=(const NodeSlab&) = delete;

  // A value-initialised node, valid until Delete or Clear.
  Node* New() {
    if (!free_.empty()) {
      Node* n = &slots_[free_.back()];
      free_.pop_back();
      *n = Node{};
      return n;
    }
    if (slots_.size() < slots_.capacity()) return &slots_.emplace_back();  // No reallocation.
    overflow_.push_back(std::make_unique<Node>());
    return overflow_.back().get();
  }

  void Delete(Node* n) {
    if (!slots_.empty() && n >= slots_.data() && n < slots_.data() + slots_.size()) {
      free_.push_back(static_cast<size_t>(n - slots_.data()));
      return;
    }
    overflow_.erase(std::find_if(overflow_.begin(), overflow_.end(),
                                 [n](const std::unique_ptr<Node>& o) { return o.get() == n; }));
  }

  // Frees every node; the next New starts from the first slot again.
  void Clear() {
    slots_.clear();  // Keeps the capacity.
    free_.clear();
    overflow_.clear();
  }

  size_t overflowed() const { return overflow_.size(); }

 private:
  std::vector<Node> slots_;
  std::vector<size_t> free_;
  std::vector<std::unique_ptr<Node>> overflow_;
};

}  // namespace rl::slam
