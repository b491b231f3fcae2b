//! How the explicit passes split their work between the pool's threads.

/// Items per parallel work item for `n` items: four equal work items for
/// each of the pool's threads, of at least `least` items (a work item costs a hand-over
/// between threads, a few µs; every item is computed alone from inputs it
/// only reads, so the results do not depend on the split).
pub fn share(n: usize, least: usize) -> usize {
    n.div_ceil(4 * rayon::current_num_threads().max(1))
        .max(least)
}

/// Items per parallel work item for `n` items where a work item costs more
/// than its hand-over (the explicit step, whose items evaluate their
/// neighbours' border contacts again): one work item for each of the pool's
/// threads, of at least `least` items.
pub fn share_one_each(n: usize, least: usize) -> usize {
    n.div_ceil(rayon::current_num_threads().max(1)).max(least)
}
