//! Writes the body `bench/inverse.sh` posts: one second of a 3-D recording at 1000 Hz (grip,
//! head and hub per frame, 0.2 mm marker noise), the model's own swing, as `POST /inverse`'s
//! JSON form.
//!
//! ```sh
//! cargo run --release --example inverse_body -- /tmp/inverse.json
//! ```

#[path = "../tests/support/recording_json.rs"]
mod recording_json;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args_os()
        .nth(1)
        .ok_or("usage: inverse_body OUTPUT.json")?;
    std::fs::write(path, recording_json::one_second_at_1000_hz().to_string())?;
    Ok(())
}
