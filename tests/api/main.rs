//! Integration tests: each starts the real service on `127.0.0.1:0` and calls it over HTTP.
//!
//! Expected numbers come from the paper (as restated in the project's model.md), from
//! identities that hold whatever the inputs, or from independent calculations in the tests.

#[path = "../support/c3d_writer.rs"]
mod c3d_writer;
#[path = "../common/mod.rs"]
mod common;
#[path = "../support/recording_json.rs"]
mod recording_json;

mod binary;
mod couples;
mod docs;
mod errors;
mod fit;
mod inspect;
mod inverse;
mod messages;
mod openapi;
mod service;
mod simulate;
mod warnings;
