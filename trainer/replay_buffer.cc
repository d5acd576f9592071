#include "trainer/replay_buffer.h"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <utility>

#include "core/random.h"

namespace uavcr::trainer {

ReplayBuffer::ReplayBuffer(int capacity, int obs_dim) : capacity_(capacity), obs_dim_(obs_dim) {
  if (capacity <= 0) {
    throw std::invalid_argument("replay capacity=" + std::to_string(capacity) +
                                " must be positive");
  }
  items_.reserve(std::min(capacity, 1 << 16));
}

void ReplayBuffer::Add(Transition t) {
  if (static_cast<int>(items_.size()) < capacity_) {
    items_.push_back(std::move(t));
  } else {
    items_[next_] = std::move(t);
  }
  next_ = (next_ + 1) % capacity_;
}

void ReplayBuffer::Clear() {
  items_.clear();
  next_ = 0;
}

void ReplayBuffer::Sample(int batch_size, std::mt19937_64& rng, Batch* batch) const {
  std::vector<int> picks(batch_size);
  int max_n = 1;
  for (int b = 0; b < batch_size; ++b) {
    picks[b] = UniformIndex(rng, size());
    max_n = std::max(max_n, items_[picks[b]].num_agents);
  }
  const int n = max_n;
  const int d = obs_dim_;
  batch->size = batch_size;
  batch->max_agents = n;
  batch->obs_dim = d;
  batch->obs.assign(static_cast<size_t>(batch_size) * n * d, 0.0f);
  batch->next_obs.assign(batch->obs.size(), 0.0f);
  batch->adjacency.assign(static_cast<size_t>(batch_size) * n * n, 0.0f);
  batch->actions.assign(static_cast<size_t>(batch_size) * n, 1);
  batch->rewards.assign(static_cast<size_t>(batch_size) * n, 0.0f);
  batch->mask.assign(batch->rewards.size(), 0.0f);
  batch->next_mask.assign(batch->rewards.size(), 0.0f);
  batch->not_done.assign(batch_size, 0.0f);
  batch->taught.assign(batch->rewards.size(), 0.0f);
  batch->labels.assign(batch->rewards.size(), 1);
  for (int b = 0; b < batch_size; ++b) {
    const Transition& t = items_[picks[b]];
    const int m = t.num_agents;
    std::copy(t.obs.begin(), t.obs.end(), batch->obs.begin() + static_cast<size_t>(b) * n * d);
    std::copy(t.next_obs.begin(), t.next_obs.end(),
              batch->next_obs.begin() + static_cast<size_t>(b) * n * d);
    float* adj = batch->adjacency.data() + static_cast<size_t>(b) * n * n;
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j < m; ++j) adj[i * n + j] = t.adjacency[i * m + j];
    }
    for (int i = m; i < n; ++i) adj[i * n + i] = 1.0f;  // padding: self loop only
    const size_t row = static_cast<size_t>(b) * n;
    for (int i = 0; i < m; ++i) {
      batch->actions[row + i] = t.actions[i];
      batch->rewards[row + i] = t.rewards[i];
      batch->mask[row + i] = t.mask[i];
      batch->next_mask[row + i] = t.next_mask[i];
      if (!t.taught.empty()) batch->taught[row + i] = t.taught[i];
      batch->labels[row + i] = t.labels.empty() ? t.actions[i] : t.labels[i];
    }
    batch->not_done[b] = t.done ? 0.0f : 1.0f;
  }
}

}  // namespace uavcr::trainer
