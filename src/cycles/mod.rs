//! Drive cycles: loading, composition, statistics.
