//! The token a run's home and its hosts share: `SWARM_HOST_TOKEN` on both
//! sides, or a host's `--token-file`. Without a matching token a host
//! admits no connection, so nothing starts.

use std::os::unix::fs::MetadataExt;
use std::path::Path;

/// The environment variable that holds the token.
pub const ENV: &str = swarm_engine::remote::HOST_TOKEN_ENV;

/// The shortest token taken: a guessable one would let anyone on the
/// network start the host's programs.
pub const MIN_LEN: usize = 16;

/// The token in [`ENV`], or why there is none to use.
pub fn from_env() -> Result<String, String> {
    match std::env::var(ENV) {
        Ok(token) => checked(token.trim().to_string(), ENV),
        Err(_) => Err(format!(
            "no token: set {ENV} to the token its `swarm host` was started with"
        )),
    }
}

/// The token in `path`: a file of the user's own that nobody else can
/// read, its first line.
pub fn from_file(path: &Path) -> Result<String, String> {
    let shown = path.display();
    let meta = std::fs::metadata(path).map_err(|e| format!("token file {shown}: {e}"))?;
    if !meta.is_file() {
        return Err(format!("token file {shown}: not a regular file"));
    }
    if meta.uid() != rustix::process::geteuid().as_raw() {
        return Err(format!("token file {shown}: not yours"));
    }
    if meta.mode() & 0o077 != 0 {
        return Err(format!(
            "token file {shown}: others may read it (mode {:o}): `chmod 600 {shown}`",
            meta.mode() & 0o777
        ));
    }
    let text = std::fs::read_to_string(path).map_err(|e| format!("token file {shown}: {e}"))?;
    let token = text.lines().next().unwrap_or("").trim().to_string();
    checked(token, &format!("token file {shown}"))
}

fn checked(token: String, origin: &str) -> Result<String, String> {
    if token.len() < MIN_LEN {
        return Err(format!(
            "{origin}: a token has at least {MIN_LEN} characters (`openssl rand -hex 16` makes one)"
        ));
    }
    if token
        .chars()
        .any(|c| c.is_whitespace() || c == ':' || c.is_control())
    {
        return Err(format!(
            "{origin}: a token has no spaces, colons or control characters"
        ));
    }
    Ok(token)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::os::unix::fs::PermissionsExt;

    #[test]
    fn a_token_file_must_be_private_and_long_enough() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("token");
        std::fs::write(&path, "0123456789abcdef0123\n").unwrap();
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o644)).unwrap();
        assert!(from_file(&path).unwrap_err().contains("others may read it"));
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o600)).unwrap();
        assert_eq!(from_file(&path).unwrap(), "0123456789abcdef0123");
        std::fs::write(&path, "short\n").unwrap();
        assert!(from_file(&path).unwrap_err().contains("at least 16"));
        std::fs::write(&path, "0123456789 abcdef0123\n").unwrap();
        assert!(from_file(&path).unwrap_err().contains("no spaces"));
        assert!(from_file(&dir.path().join("none")).is_err());
    }
}
