// A process-wide setting of a dependency (OMPL's log level, MuJoCo's error hooks) that library
// calls change only while they run: the first of any concurrent calls saves the setting and
// applies the library's value, the last one to finish puts the saved value back. Another
// thread of the caller's own sees the library's value while a call runs: the setting is
// process-wide, nothing can scope it to a thread.
//
// Setting: a type with `using Value = ...; static Value Get(); static void Set(Value);`.
#pragma once

#include <mutex>

namespace tvmmp::planner {

template <class Setting>
class ScopedSetting {
 public:
  explicit ScopedSetting(typename Setting::Value value) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (users_++ == 0) {
      saved_ = Setting::Get();
      Setting::Set(value);
    }
  }
  ~ScopedSetting() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (--users_ == 0) Setting::Set(saved_);
  }
  ScopedSetting(const ScopedSetting&) = delete;
  ScopedSetting& operator=(const ScopedSetting&) = delete;

 private:
  static inline std::mutex mutex_;
  static inline int users_ = 0;
  static inline typename Setting::Value saved_{};
};

}  // namespace tvmmp::planner
