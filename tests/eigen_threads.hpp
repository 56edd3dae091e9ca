#pragma once
// EigenThreads guard(n): Eigen's products and the fused ops (which take Eigen::nbThreads()) run on
// n threads for the guard's life (n = 0 leaves them as they are); the count is restored after,
// even when an assertion ends the test early.

#include <Eigen/Core>

class EigenThreads {
 public:
  explicit EigenThreads(int n) : threads_(Eigen::nbThreads()) {
    if (n > 0) Eigen::setNbThreads(n);
  }
  ~EigenThreads() { Eigen::setNbThreads(threads_); }
  EigenThreads(const EigenThreads&) = delete;
  EigenThreads& operator=(const EigenThreads&) = delete;

 private:
  int threads_;
};
