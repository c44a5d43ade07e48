// Giving back what a grown list no longer needs: a vector that grew by doubling holds up to twice
// its size, and a solve keeps millions of such lists (the links of every node) to the end.
#pragma once

#include <vector>

namespace radiosity {

// Reallocates `list` to its size where more than an eighth of its capacity is unused (a nearly
// full list is not worth the copy).
template <class T>
void release_slack(std::vector<T>& list) {
  if (list.capacity() - list.size() > list.capacity() / 8) list.shrink_to_fit();
}

}  // namespace radiosity
