//! riss-math
