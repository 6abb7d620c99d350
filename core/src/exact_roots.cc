// The exact first crossing's one compiled copy (exact_roots.h says why it is out of line).
#include "pcube/internal/exact_roots.h"

namespace pcube {

template <typename T>
[[gnu::noinline]] T ExactFirstCrossingOutOfLine(const T* c) {
  return ExactFirstCrossingRef(c);
}

template float ExactFirstCrossingOutOfLine<float>(const float*);
template double ExactFirstCrossingOutOfLine<double>(const double*);

}  // namespace pcube
