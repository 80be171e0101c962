//! The themes' names, as the config and `--theme` spell them (the tables
//! are the views': `ui::palette`).

/// A theme by name: `theme = "dark" | "light" | "mono"` and `--theme`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ThemeName {
    Dark,
    Light,
    Mono,
}

impl ThemeName {
    pub const ALL: [ThemeName; 3] = [ThemeName::Dark, ThemeName::Light, ThemeName::Mono];

    pub fn as_str(self) -> &'static str {
        match self {
            ThemeName::Dark => "dark",
            ThemeName::Light => "light",
            ThemeName::Mono => "mono",
        }
    }
}

impl std::fmt::Display for ThemeName {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A theme name that is none of them.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("expected a theme dark, light or mono, got `{0}`")]
pub struct ThemeNameError(pub String);

impl std::str::FromStr for ThemeName {
    type Err = ThemeNameError;

    fn from_str(s: &str) -> Result<ThemeName, ThemeNameError> {
        ThemeName::ALL
            .into_iter()
            .find(|n| n.as_str() == s.trim())
            .ok_or_else(|| ThemeNameError(s.chars().take(40).collect()))
    }
}
