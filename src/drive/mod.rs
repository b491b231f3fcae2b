//! Drivers: the run loop and the ways of advancing a state to the next
//! recorded cycle (quasi-static with jumps, explicit dynamics).

pub mod explicit;
pub mod jump;
pub mod run_loop;
