fn main() -> std::process::ExitCode {
    robot_agent::cli::main(std::env::args_os())
}
