#pragma once

namespace occamview {

/// The thread count a `num_threads` setting asks for: `requested` when > 0, else OpenMP's default
/// (0 means every thread the machine offers, as each such setting documents).
int resolveThreads(int requested);

}  // namespace occamview
