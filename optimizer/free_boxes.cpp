#include "optimizer/free_boxes.hpp"

#include <algorithm>
#include <utility>

namespace ivm::opt {

std::vector<Box> merged(std::vector<Box> boxes) {
  for (bool joined = true; joined;) {
    joined = false;
    for (std::size_t i = 0; i < boxes.size() && !joined; ++i)
      for (std::size_t j = i + 1; j < boxes.size() && !joined; ++j) {
        int differ = -1, count = 0;
        for (std::size_t v = 0; v < boxes[i].size(); ++v)
          if (boxes[i][v] != boxes[j][v]) differ = static_cast<int>(v), ++count;
        if (count != 1) continue;
        const Interval &a = boxes[i][differ], &b = boxes[j][differ];
        if (a.hi() == b.lo() || b.hi() == a.lo()) {
          boxes[i][differ] = hull(a, b);
          boxes.erase(boxes.begin() + static_cast<std::ptrdiff_t>(j));
          joined = true;
        }
      }
  }
  return boxes;
}

bool inside(const FreeValues& x, const Box& b) {
  for (std::size_t v = 0; v < b.size(); ++v)
    if (!(b[v].lo() <= x[v] && x[v] <= b[v].hi())) return false;
  return true;
}

bool segment_inside(const FreeValues& a, const FreeValues& b, const std::vector<Box>& boxes) {
  for (const Box& box : boxes)
    if (inside(a, box) && inside(b, box)) return true;
  return false;
}

std::vector<Box> intersections(const std::vector<Box>& a, const std::vector<Box>& b) {
  std::vector<Box> out;
  for (const Box& x : a)
    for (const Box& y : b) {
      Box z(x.size());
      bool empty = false;
      for (std::size_t v = 0; v < x.size(); ++v) {
        z[v] = intersect(x[v], y[v]);
        empty |= z[v].is_empty();
      }
      if (!empty) out.push_back(std::move(z));
    }
  return out;
}

std::vector<FreeValues> lattice(std::vector<Box> boxes, int per, std::size_t cap) {
  std::sort(boxes.begin(), boxes.end(), [](const Box& a, const Box& b) { return a[0].width() > b[0].width(); });
  std::vector<FreeValues> out;
  for (const Box& b : boxes) {
    const int k = b.size() == 1 ? per : 3;
    std::size_t total = 1;
    for (std::size_t v = 0; v < b.size(); ++v) total *= static_cast<std::size_t>(k);
    for (std::size_t idx = 0; idx < total && out.size() < cap; ++idx) {
      FreeValues x(b.size());
      std::size_t rest = idx;
      for (std::size_t v = 0; v < b.size(); ++v) {
        const double f = (static_cast<double>(rest % k) + 0.5) / k;
        rest /= k;
        x[v] = b[v].is_degenerate() ? b[v].lo() : b[v].lo() + (b[v].hi() - b[v].lo()) * f;
      }
      out.push_back(std::move(x));
    }
  }
  return out;
}

}  // namespace ivm::opt
