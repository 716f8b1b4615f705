#include "coordinator/writer.h"

#include <exception>

namespace swarmgrid::coordinator {

Writer::Writer(Store store) : store_(std::move(store)), thread_([this] { loop(); }) {}

Writer::~Writer() {
  if (thread_.joinable()) finish();
}

size_t Writer::waiting() const {
  return batch_.steps.size() + batch_.updates.size() + batch_.results.size() +
         batch_.workers.size();
}

void Writer::update(JobUpdate update) {
  std::lock_guard lock(mutex_);
  batch_.updates.push_back(std::move(update));
  if (waiting() >= kBatchMax) wake_.notify_one();
}

void Writer::result(ResultRecord record) {
  std::lock_guard lock(mutex_);
  batch_.results.push_back(std::move(record));
  if (waiting() >= kBatchMax) wake_.notify_one();
}

void Writer::worker(WorkerSeen seen) {
  std::lock_guard lock(mutex_);
  batch_.workers.push_back(std::move(seen));
}

void Writer::step(StrategyStep step) {
  std::lock_guard lock(mutex_);
  batch_.steps.push_back(std::move(step));
}

std::optional<std::string> Writer::error() const {
  std::lock_guard lock(mutex_);
  return error_;
}

std::optional<std::string> Writer::finish() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_one();
  if (thread_.joinable()) thread_.join();
  try {
    store_.close_run();
  } catch (const std::exception& e) {
    std::lock_guard lock(mutex_);
    if (!error_) error_ = e.what();
  }
  return error();
}

void Writer::loop() {
  while (true) {
    Batch batch;
    bool last = false;
    {
      std::unique_lock lock(mutex_);
      wake_.wait_for(lock, kBatchInterval, [&] { return stopping_ || waiting() >= kBatchMax; });
      std::swap(batch, batch_);
      last = stopping_;
      if (error_) {
        // After a failed commit nothing more is written: the file keeps its last good state.
        if (last) return;
        continue;
      }
    }
    if (!batch.empty()) {
      try {
        const BatchReport report = store_.commit(batch);
        committed_ += report.results_committed;
        duplicates_ += static_cast<int64_t>(report.duplicate_results.size());
      } catch (const std::exception& e) {
        std::lock_guard lock(mutex_);
        error_ = std::string("writing the results store failed: ") + e.what();
      }
    }
    if (last) return;
  }
}

}  // namespace swarmgrid::coordinator
