//! ggl-model: gradients against finite differences, initial losses, persistence, training.

mod gradients;
