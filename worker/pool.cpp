#include "worker/pool.h"

#include <fcntl.h>
#include <unistd.h>

#include <stdexcept>
#include <system_error>

namespace swarmgrid::worker {

struct Pool::Shared {
  Runner runner;
  std::mutex mutex;
  std::condition_variable ready;
  std::deque<proto::Job> queue;
  std::vector<proto::Message> finished;
  bool stopping = false;
  int pipe_read = -1, pipe_write = -1;

  ~Shared() {
    if (pipe_read >= 0) ::close(pipe_read);
    if (pipe_write >= 0) ::close(pipe_write);
  }
};

Pool::Pool(int threads, Runner runner) : shared_(std::make_shared<Shared>()) {
  shared_->runner = std::move(runner);
  int fds[2];
  if (::pipe(fds) != 0) throw std::system_error(errno, std::generic_category(), "pipe");
  shared_->pipe_read = fds[0];
  shared_->pipe_write = fds[1];
  for (int fd : fds) ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK);
  for (int i = 0; i < threads; ++i) threads_.emplace_back(loop, shared_);
}

Pool::~Pool() {
  {
    std::lock_guard lock(shared_->mutex);
    shared_->stopping = true;
  }
  shared_->ready.notify_all();
  for (std::thread& t : threads_) {
    if (t.joinable()) t.join();
  }
}

void Pool::submit(proto::Job job) {
  {
    std::lock_guard lock(shared_->mutex);
    shared_->queue.push_back(std::move(job));
  }
  shared_->ready.notify_one();
}

std::vector<proto::Message> Pool::take_finished() {
  std::lock_guard lock(shared_->mutex);
  std::vector<proto::Message> out;
  out.swap(shared_->finished);
  return out;
}

int Pool::wake_fd() const {
  return shared_->pipe_read;
}

void Pool::drain() {
  char buffer[256];
  while (::read(shared_->pipe_read, buffer, sizeof buffer) > 0) {
  }
}

void Pool::abandon() {
  {
    std::lock_guard lock(shared_->mutex);
    shared_->stopping = true;
    shared_->queue.clear();
  }
  shared_->ready.notify_all();
  for (std::thread& t : threads_) t.detach();
  threads_.clear();
}

void Pool::loop(const std::shared_ptr<Shared>& shared) {
  while (true) {
    proto::Job job;
    {
      std::unique_lock lock(shared->mutex);
      shared->ready.wait(lock, [&] { return shared->stopping || !shared->queue.empty(); });
      if (shared->stopping && shared->queue.empty()) return;
      job = std::move(shared->queue.front());
      shared->queue.pop_front();
    }
    proto::Message outcome;
    try {
      outcome = shared->runner(job);
    } catch (const std::exception& e) {
      outcome = proto::Error{job.lease, e.what()};
    } catch (...) {
      outcome = proto::Error{job.lease, "the job failed with an unknown exception"};
    }
    {
      std::lock_guard lock(shared->mutex);
      shared->finished.push_back(std::move(outcome));
    }
    const char byte = 1;
    // A full pipe already wakes the reader: a failed write loses nothing.
    [[maybe_unused]] const ssize_t n = ::write(shared->pipe_write, &byte, 1);
  }
}

}  // namespace swarmgrid::worker
