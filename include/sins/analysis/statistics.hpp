// sins/analysis/statistics.hpp — running moments of the navigation errors, merged in a fixed order.
//
// For each output time and each error component the Monte Carlo keeps (n, mean, M2), updated by
// Welford's recurrence within a block of realizations and merged between blocks by Chan, Golub &
// LeVeque (1979) ("Updating formulae and a pairwise algorithm for computing sample variances"):
//   δ = m_b − m_a,  n = n_a + n_b,  m = m_a + δ·n_b/n,  M2 = M2_a + M2_b + δ²·n_a·n_b/n.
// Floating-point addition is not associative, so bit-identical results for any thread count
// (and for a cluster) need a reduction order that does not depend on scheduling: realizations
// are grouped in blocks of `block_size` consecutive indices, and blocks are merged along the
// canonical binary tree over block indices (node (level L, index i) covers blocks
// [i·2^L, (i+1)·2^L) ∩ [0, n_blocks); a node whose right child is empty equals its left child).
// Any chunking of the realizations into aligned runs of 2^L blocks reproduces the same tree.
//
// Statistics derived from the moments (docs and Python): per-axis mean; RMS about zero
// √(m² + M2/n); sample std √(M2/(n−1)).
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

namespace sins {

/// Error components stored per output time: δR_B (3), δV_B (3), φ_B (3), φ_S (3).
inline constexpr int error_components = 12;

/// Moments of `components` values at each of `n_out` output times, over `count` realizations.
struct ErrorMoments {
  std::size_t n_out{0};
  std::uint64_t count{0};
  std::vector<double> mean;  ///< n_out × components, row-major
  std::vector<double> m2;    ///< Σ (x − mean)², same layout
  int components{error_components};  ///< values per output time (the errors: error_components)

  ErrorMoments() = default;
  explicit ErrorMoments(std::size_t n, int c = error_components)
      : n_out(n), mean(n * std::size_t(c), 0.0), m2(n * std::size_t(c), 0.0), components(c) {}

  /// Welford update with one realization's values x[n_out × components].
  void add(const double* x) noexcept {
    ++count;
    const double inv = 1.0 / double(count);
    for (std::size_t i = 0; i < mean.size(); ++i) {
      const double d = x[i] - mean[i];
      mean[i] += d * inv;
      m2[i] += d * (x[i] - mean[i]);
    }
  }

  /// Components [first, first + c) of every output time as moments of their own (a Monte Carlo
  /// that records more than the errors keeps them in one set and splits it at the end).
  ErrorMoments columns(int first, int c) const {
    ErrorMoments r(n_out, c);
    r.count = count;
    for (std::size_t j = 0; j < n_out; ++j)
      for (int i = 0; i < c; ++i) {
        r.mean[j * std::size_t(c) + std::size_t(i)] = mean[j * std::size_t(components) + std::size_t(first + i)];
        r.m2[j * std::size_t(c) + std::size_t(i)] = m2[j * std::size_t(components) + std::size_t(first + i)];
      }
    return r;
  }

  /// Chan et al. merge of b into *this (b after *this in realization order).
  void merge(const ErrorMoments& b) noexcept {
    if (b.count == 0) return;
    if (count == 0) {
      *this = b;
      return;
    }
    const double na = double(count), nb = double(b.count), n = na + nb;
    const double wb = nb / n, wab = na * nb / n;
    for (std::size_t i = 0; i < mean.size(); ++i) {
      const double d = b.mean[i] - mean[i];
      mean[i] += d * wb;
      m2[i] += b.m2[i] + d * d * wab;
    }
    count += b.count;
  }
};

/// Merges leaves (blocks) along the canonical binary tree over [first_block, end_block) of a
/// study of `n_blocks` blocks; the root is the node covering the whole range. Not thread-safe
/// (the engine guards it with a mutex).
class TreeReducer {
 public:
  TreeReducer(std::size_t first_block, std::size_t end_block) : first_(first_block), end_(end_block) {}

  /// Inserts block `b`'s moments and merges every completed sibling pair upwards.
  void add_leaf(std::size_t b, ErrorMoments&& m) {
    int level = 0;
    std::size_t index = b;
    for (;;) {
      if (covers_range(level, index)) {
        root_ = std::move(m);
        done_ = true;
        return;
      }
      const std::size_t sibling = index ^ 1u;
      if (!exists(level, sibling)) {  // empty right sibling: promote alone
        index >>= 1;
        ++level;
        continue;
      }
      auto it = pending_.find({level, sibling});
      if (it == pending_.end()) {
        pending_.emplace(std::make_pair(level, index), std::move(m));
        return;
      }
      ErrorMoments merged;
      if (index & 1u) {  // left sibling waiting: left.merge(right)
        merged = std::move(it->second);
        merged.merge(m);
      } else {
        merged = std::move(m);
        merged.merge(it->second);
      }
      pending_.erase(it);
      m = std::move(merged);
      index >>= 1;
      ++level;
    }
  }

  bool done() const noexcept { return done_; }
  ErrorMoments& root() noexcept { return root_; }

 private:
  std::size_t node_begin(int level, std::size_t index) const noexcept { return index << level; }
  // A node exists when it holds at least one block of the range.
  bool exists(int level, std::size_t index) const noexcept {
    const std::size_t b = node_begin(level, index);
    const std::size_t e = b + (std::size_t(1) << level);
    return b < end_ && e > first_;
  }
  bool covers_range(int level, std::size_t index) const noexcept {
    const std::size_t b = node_begin(level, index);
    return b <= first_ && b + (std::size_t(1) << level) >= end_;
  }

  std::size_t first_, end_;
  std::map<std::pair<int, std::size_t>, ErrorMoments> pending_;
  ErrorMoments root_;
  bool done_{false};
};

}  // namespace sins
