// Makes the system refuse every new thread for a scope, as a memory or process
// limit would: the default stack size of new threads is set to 1 TiB, which no
// address space allows (pthread_create fails with EAGAIN/ENOMEM). Restored after.
//
//   test::RefuseNewThreads refuse;
//   if (!refuse.ok()) GTEST_SKIP();
#pragma once

#include <pthread.h>

#include <cstddef>

namespace ste::test {

class RefuseNewThreads {
 public:
  RefuseNewThreads() {
    saved_ok_ = pthread_getattr_default_np(&saved_) == 0;
    pthread_attr_t a;
    pthread_attr_init(&a);
    ok_ = saved_ok_ && pthread_attr_setstacksize(&a, std::size_t{1} << 40) == 0 && pthread_setattr_default_np(&a) == 0;
    pthread_attr_destroy(&a);
  }
  ~RefuseNewThreads() {
    if (!saved_ok_) return;
    pthread_setattr_default_np(&saved_);
    pthread_attr_destroy(&saved_);
  }
  RefuseNewThreads(const RefuseNewThreads&) = delete;
  RefuseNewThreads& operator=(const RefuseNewThreads&) = delete;
  bool ok() const { return ok_; }

 private:
  pthread_attr_t saved_;
  bool saved_ok_ = false, ok_ = false;
};

}  // namespace ste::test
