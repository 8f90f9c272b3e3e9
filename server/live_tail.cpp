#include "live_tail.h"

#include <algorithm>

namespace ultron::server {

LiveTail::LiveTail(uv_loop_t* loop, double poll_interval_s)
    : loop_(loop), interval_ms_(std::max<uint64_t>(1, static_cast<uint64_t>(poll_interval_s * 1000))) {
  uv_timer_init(loop_, &timer_);
  timer_.data = this;
}

void LiveTail::wait(const std::shared_ptr<ServedFile>& file, LiveWaiter* w) {
  cancel(w);
  Watch& watch = watches_[file.get()];
  if (!watch.file) {
    watch.file = file;
    Result<FileStat> st = file->stat();
    if (st.ok()) watch.seen = *st;
    watch.last_wake_ms = uv_now(loop_);
  }
  watch.waiters.push_back(w);
  waiting_[w] = file.get();
  if (!running_) {
    uv_timer_start(&timer_, on_tick, interval_ms_, interval_ms_);
    running_ = true;
  }
}

void LiveTail::cancel(LiveWaiter* w) {
  auto it = waiting_.find(w);
  if (it == waiting_.end()) return;
  auto watch = watches_.find(it->second);
  waiting_.erase(it);
  if (watch == watches_.end()) return;
  std::vector<LiveWaiter*>& list = watch->second.waiters;
  list.erase(std::remove(list.begin(), list.end(), w), list.end());
  if (list.empty()) watches_.erase(watch);
}

void LiveTail::on_tick(uv_timer_t* t) { static_cast<LiveTail*>(t->data)->tick(); }

void LiveTail::tick() {
  const uint64_t now = uv_now(loop_);
  std::vector<LiveWaiter*> woken;
  for (auto it = watches_.begin(); it != watches_.end();) {
    Watch& w = it->second;
    Result<FileStat> st = w.file->stat();
    const bool changed = !st.ok() || st->size != w.seen.size || st->mtime_ns != w.seen.mtime_ns;
    if (!changed && now - w.last_wake_ms < 1000) {
      ++it;
      continue;
    }
    for (LiveWaiter* l : w.waiters) waiting_.erase(l);
    woken.insert(woken.end(), w.waiters.begin(), w.waiters.end());
    it = watches_.erase(it);
  }
  wake(std::move(woken));
}

void LiveTail::wake(std::vector<LiveWaiter*> list) {
  // Waiters may wait again (or go away) from their callback: the lists are detached first.
  for (LiveWaiter* l : list) l->on_file_changed();
  if (watches_.empty() && running_) {
    uv_timer_stop(&timer_);
    running_ = false;
  }
}

void LiveTail::wake_all() {
  std::vector<LiveWaiter*> all;
  for (auto& [file, w] : watches_) all.insert(all.end(), w.waiters.begin(), w.waiters.end());
  watches_.clear();
  waiting_.clear();
  wake(std::move(all));
}

void LiveTail::close() {
  uv_timer_stop(&timer_);
  running_ = false;
  uv_close(reinterpret_cast<uv_handle_t*>(&timer_), nullptr);
}

}  // namespace ultron::server
