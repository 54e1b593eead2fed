//! Named keys: enums that stand for the snake_case names the reports and files use (a body's
//! landmarks and measurements, a garment's patches), so a typo is a compile error instead of a
//! panic on a missing map key. Each serialises to its name, and the variants are declared in the
//! order of their names, so a `BTreeMap` keyed by them writes its JSON in the same order as one
//! keyed by the names.

/// `named_keys! { /// doc  pub enum Name { Variant = "name", ... } }`: the enum, its `ALL`, its
/// `name()`, `Display` and `FromStr` (by name).
macro_rules! named_keys {
    ($(#[$meta:meta])* pub enum $name:ident { $($(#[$vmeta:meta])* $v:ident = $s:literal,)* }) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize)]
        pub enum $name {
            $($(#[$vmeta])* #[serde(rename = $s)] $v,)*
        }

        impl $name {
            /// Every key, in the order of their names.
            pub const ALL: &'static [$name] = &[$($name::$v,)*];

            /// The name reports and files use.
            pub fn name(self) -> &'static str {
                match self {
                    $($name::$v => $s,)*
                }
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.name())
            }
        }

        impl std::str::FromStr for $name {
            type Err = String;
            fn from_str(s: &str) -> Result<$name, String> {
                $name::ALL
                    .iter()
                    .copied()
                    .find(|k| k.name() == s)
                    .ok_or_else(|| format!("no {} is called '{s}'", stringify!($name)))
            }
        }
    };
}

pub(crate) use named_keys;

#[cfg(test)]
mod tests {
    named_keys! {
        /// A test's keys.
        pub enum Key {
            Apple = "apple",
            /// Documented variants keep their docs.
            Banana = "banana",
        }
    }

    /// Names round-trip, serialise as themselves, and order as their names do.
    #[test]
    fn keys_are_their_names() {
        assert_eq!(Key::Banana.name(), "banana");
        assert_eq!("apple".parse::<Key>(), Ok(Key::Apple));
        assert!("cherry".parse::<Key>().is_err());
        assert_eq!(serde_json::to_string(&Key::Apple).unwrap(), "\"apple\"");
        let map: std::collections::BTreeMap<Key, u8> = [(Key::Banana, 2), (Key::Apple, 1)].into();
        assert_eq!(
            serde_json::to_string(&map).unwrap(),
            r#"{"apple":1,"banana":2}"#
        );
        for k in [
            crate::body::measure::Landmark::ALL,
            crate::body::measure::Landmark::ALL,
        ] {
            assert!(k.windows(2).all(|w| w[0].name() < w[1].name()));
        }
        let m = crate::body::measure::Measure::ALL;
        assert!(m.windows(2).all(|w| w[0].name() < w[1].name()));
    }
}
