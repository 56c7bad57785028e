#![doc = include_str!("../../README.md")]
//! (The workspace README above is compiled and run as this crate's doc test.)
