fn main() -> std::process::ExitCode {
    radar_emulator::cli::main(std::env::args_os())
}
