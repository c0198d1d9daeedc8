#include "occamview/core/threads.h"

#include <omp.h>

namespace occamview {

int resolveThreads(int requested) { return requested > 0 ? requested : omp_get_max_threads(); }

}  // namespace occamview
