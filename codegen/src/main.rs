//! `dynsimp`: the command-line face of dynsimp-codegen (see `dynsimp --help`). The command
//! line is a private part of the library, so that what it reads need not be public API.

fn main() -> std::process::ExitCode {
    dynsimp_codegen::run_command_line()
}
