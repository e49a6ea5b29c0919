#include "core/light_blobs.h"

#include <algorithm>
#include <numeric>

#include "core/pixel_kernels.h"

namespace vlp {
namespace {

struct Run {
  int y = 0;
  int x0 = 0;  // inclusive
  int x1 = 0;  // inclusive
};

int find_root(std::vector<int>& parent, int i) {
  while (parent[static_cast<std::size_t>(i)] != i) {
    const int up = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])];
    parent[static_cast<std::size_t>(i)] = up;  // path halving
    i = up;
  }
  return i;
}

void unite(std::vector<int>& parent, int a, int b) {
  a = find_root(parent, a);
  b = find_root(parent, b);
  if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
}

bool same_disc(const Blob& a, const Blob& b, const BlobMergeRule& rule) {
  const int overlap = std::min(a.x_max, b.x_max) - std::max(a.x_min, b.x_min) + 1;
  const int narrower = std::min(a.width(), b.width());
  if (overlap < rule.min_column_overlap * narrower) return false;
  const int gap = std::max(a.y_min, b.y_min) - std::min(a.y_max, b.y_max) - 1;
  return gap <= rule.max_row_gap;
}

}  // namespace

std::vector<Blob> find_blobs(const GrayImageView& image, std::uint8_t threshold,
                             const BlobMergeRule& rule) {
  if (image.empty() || image.stride_bytes < image.width_px) return {};

  // Runs of bright pixels, joined 8-connected to the runs of the row above.
  // A lit disc has a run or two per row: reserving that up front saves the
  // vectors' doublings (measurable on the server, which runs this per crop).
  std::vector<Run> runs;
  std::vector<int> parent;
  const auto expected_runs = static_cast<std::size_t>(std::min(2 * image.height_px, kMaxBlobRuns));
  runs.reserve(expected_runs);
  parent.reserve(expected_runs);
  int previous_begin = 0, previous_end = 0;  // runs of the row above
  for (int y = 0; y < image.height_px && static_cast<int>(runs.size()) < kMaxBlobRuns; ++y) {
    const std::uint8_t* row = image.row(y);
    const int row_begin = static_cast<int>(runs.size());
    int x = 0;
    while (x < image.width_px) {
      x = pixel::first_at_least(row, x, image.width_px, threshold);
      if (x == image.width_px) break;
      const int x0 = x;
      x = pixel::first_below(row, x, image.width_px, threshold);
      if (static_cast<int>(runs.size()) >= kMaxBlobRuns) break;
      const int id = static_cast<int>(runs.size());
      runs.push_back(Run{y, x0, x - 1});
      parent.push_back(id);
      for (int p = previous_begin; p < previous_end; ++p) {
        const Run& above = runs[static_cast<std::size_t>(p)];
        if (above.x1 < x0 - 1) continue;
        if (above.x0 > x) break;  // runs of a row are sorted by x
        unite(parent, id, p);
      }
    }
    previous_begin = row_begin;
    previous_end = static_cast<int>(runs.size());
  }

  // Components -> boxes.
  std::vector<int> slot(runs.size(), -1);
  std::vector<Blob> blobs;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const int root = find_root(parent, static_cast<int>(i));
    int& s = slot[static_cast<std::size_t>(root)];
    const Run& r = runs[i];
    if (s < 0) {
      s = static_cast<int>(blobs.size());
      blobs.push_back(Blob{r.x0, r.y, r.x1, r.y, 0});
    }
    Blob& b = blobs[static_cast<std::size_t>(s)];
    b.x_min = std::min(b.x_min, r.x0);
    b.x_max = std::max(b.x_max, r.x1);
    b.y_min = std::min(b.y_min, r.y);
    b.y_max = std::max(b.y_max, r.y);
    b.pixel_count += r.x1 - r.x0 + 1;
  }

  // Bound the quadratic merge below: keep the largest components.
  constexpr std::size_t kMaxMergeCandidates = 4 * kMaxBlobs;
  auto larger = [](const Blob& a, const Blob& b) { return a.pixel_count > b.pixel_count; };
  if (blobs.size() > kMaxMergeCandidates) {
    std::nth_element(blobs.begin(), blobs.begin() + kMaxMergeCandidates, blobs.end(), larger);
    blobs.resize(kMaxMergeCandidates);
  }

  // Merge the stripe bands of one disc; a merged box may reach further
  // bands, so repeat until nothing changes.
  std::vector<bool> alive(blobs.size(), true);
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t i = 0; i < blobs.size(); ++i) {
      if (!alive[i]) continue;
      for (std::size_t j = i + 1; j < blobs.size(); ++j) {
        if (!alive[j] || !same_disc(blobs[i], blobs[j], rule)) continue;
        Blob& a = blobs[i];
        const Blob& b = blobs[j];
        a.x_min = std::min(a.x_min, b.x_min);
        a.x_max = std::max(a.x_max, b.x_max);
        a.y_min = std::min(a.y_min, b.y_min);
        a.y_max = std::max(a.y_max, b.y_max);
        a.pixel_count += b.pixel_count;
        alive[j] = false;
        changed = true;
      }
    }
  }
  std::vector<Blob> merged;
  for (std::size_t i = 0; i < blobs.size(); ++i) {
    if (alive[i]) merged.push_back(blobs[i]);
  }
  std::sort(merged.begin(), merged.end(), larger);
  if (merged.size() > static_cast<std::size_t>(kMaxBlobs)) merged.resize(kMaxBlobs);
  return merged;
}

}  // namespace vlp
