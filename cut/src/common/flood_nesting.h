#pragma once
// Nesting levels of the faces of a planar subdivision by flood fill, for both cuts' triangulations:
// from the seeds (level 0), one level more per border edge crossed; the odd levels are inside the
// border loops. Cost O(#faces).

#include <vector>

namespace cut::common {

// level(f): f's level, -1 until set; neighbours(f, visit) calls visit(g, acrossBorder) for each face g
// next to f.
template <class Face, class Level, class Neighbours>
void floodNesting(std::vector<Face> seeds, Level level, Neighbours neighbours) {
  std::vector<Face> next, queue;
  for (int l = 0; !seeds.empty(); ++l, seeds.swap(next), next.clear())
    for (const Face& first : seeds) {
      if (level(first) != -1) continue;
      level(first) = l;
      queue.assign(1, first);
      while (!queue.empty()) {
        const Face f = queue.back();
        queue.pop_back();
        neighbours(f, [&](const Face& g, bool acrossBorder) {
          if (level(g) != -1) return;
          if (acrossBorder) {
            next.push_back(g);
          } else {
            level(g) = l;
            queue.push_back(g);
          }
        });
      }
    }
}

}  // namespace cut::common
