fn main() -> std::process::ExitCode {
    world_server::cli::main(std::env::args_os())
}
