//! Runs the `otg-servo` binary as a process with piped standard streams (shared by the
//! `*_cli` integration tests).
#![allow(dead_code)]

use std::io::Write;
use std::process::{Command, Output, Stdio};

/// Runs `otg-servo ARGS` with `input` on its standard input and returns its exit status and
/// outputs. The input is written from a second thread, so a tool that answers while it reads
/// cannot dead-lock on a full pipe; a tool that exits before reading everything (it refused
/// its arguments) is not an error here: its status and output are what the tests assert.
pub fn run_tool(args: &[&str], input: &str) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_otg-servo"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .env("RUST_BACKTRACE", "0")
        .spawn()
        .expect("the binary starts");
    let mut stdin = child.stdin.take().expect("stdin is piped");
    let input = input.to_owned();
    let writer = std::thread::spawn(move || match stdin.write_all(input.as_bytes()) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {}
        Err(e) => panic!("stdin takes the input: {e}"),
    });
    let out = child.wait_with_output().expect("the binary runs");
    writer.join().expect("the input writer finishes");
    out
}
