#pragma once

// The coordinator's store writer: a thread that owns the Store and commits what the network
// loop hands it in batched transactions, so that SQLite never stalls the poll loop. A commit
// happens when kBatchInterval has passed since the last one or kBatchMax items are waiting.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "store/store.h"

namespace swarmgrid::coordinator {

inline constexpr std::chrono::milliseconds kBatchInterval{50};
inline constexpr size_t kBatchMax = 2000;

class Writer {
 public:
  explicit Writer(Store store);
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;
  ~Writer();  // finish() if not done yet

  void update(JobUpdate update);
  void result(ResultRecord record);
  void worker(WorkerSeen seen);
  // A method search's step: committed with (or before) the next updates, in one transaction.
  void step(StrategyStep step);

  // Commits what is waiting, stops the thread, and marks the run ended in the store
  // (Store::close_run). Returns the first error, if any commit failed.
  std::optional<std::string> finish();
  // The first commit error, once one happened (the coordinator then stops).
  std::optional<std::string> error() const;
  int64_t results_committed() const { return committed_.load(); }
  int64_t duplicates() const { return duplicates_.load(); }

 private:
  void loop();
  size_t waiting() const;

  Store store_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  Batch batch_;
  bool stopping_ = false;
  std::optional<std::string> error_;
  std::atomic<int64_t> committed_{0}, duplicates_{0};
  std::thread thread_;
};

}  // namespace swarmgrid::coordinator
