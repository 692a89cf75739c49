//! [`keyword_enum!`]: `Display` and `FromStr` for an enum of unit variants, each named by one
//! keyword (a CLI value, a TOML string), so that the two directions cannot disagree.

/// Implements `Display` (the keyword) and `FromStr` (the keyword back, else an error listing
/// every keyword) for an enum of unit variants:
/// `keyword_enum!(FoldScheme { Shuffled => "shuffled", Blocks => "blocks" });`
#[macro_export]
macro_rules! keyword_enum {
    ($t:ident { $($v:ident => $k:literal),+ $(,)? }) => {
        impl ::std::fmt::Display for $t {
            fn fmt(&self, f: &mut ::std::fmt::Formatter<'_>) -> ::std::fmt::Result {
                f.write_str(match self {
                    $($t::$v => $k,)+
                })
            }
        }

        impl ::std::str::FromStr for $t {
            type Err = String;

            fn from_str(s: &str) -> ::std::result::Result<Self, String> {
                match s {
                    $($k => Ok($t::$v),)+
                    _ => Err(format!(
                        "{s:?}: expected {}",
                        [$($k),+].join(" or ")
                    )),
                }
            }
        }
    };
}

#[cfg(test)]
mod tests {
    #[derive(Debug, PartialEq)]
    enum Side {
        Left,
        Right,
    }
    keyword_enum!(Side { Left => "left", Right => "right" });

    #[test]
    fn keywords_round_trip_and_others_are_named() {
        for s in [Side::Left, Side::Right] {
            assert_eq!(s.to_string().parse::<Side>(), Ok(s));
        }
        assert_eq!(
            "up".parse::<Side>(),
            Err("\"up\": expected left or right".into())
        );
    }
}
