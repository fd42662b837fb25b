//! ggl-model: gradients against finite differences, initial losses, persistence, training.

mod common;
mod encoder;
mod fit;
mod frame;
mod freeze;
mod gaps;
mod gradients;
mod init_and_persistence;
mod local;
mod normals;
mod overfit;
mod prior;
mod settings;
mod toy;
mod training;
mod widen;
