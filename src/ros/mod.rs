//! The ROS 2 layer: a thin translation between the world and the DDS graph. Nothing here
//! reaches into solver internals; the physics never sees a message.

pub mod bridge;
pub mod cloud;
pub mod inputs;
pub mod msgs;
pub mod names;
pub mod node;
