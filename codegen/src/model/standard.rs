//! Naming and numbering of Khalil's standard inertial parameters.

use crate::symbolic::ParamId;

/// Khalil's order of the parameters of one link.
pub const KINDS: [&str; 11] = [
    "XX", "XY", "XZ", "YY", "YZ", "ZZ", "MX", "MY", "MZ", "M", "Ia",
];
/// Number of standard parameters of a link.
pub const PER_LINK: usize = KINDS.len();

/// Index of a kind in [`KINDS`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// `XX` (kg·m²).
    XX = 0,
    /// `XY` (kg·m²).
    XY = 1,
    /// `XZ` (kg·m²).
    XZ = 2,
    /// `YY` (kg·m²).
    YY = 3,
    /// `YZ` (kg·m²).
    YZ = 4,
    /// `ZZ` (kg·m²).
    ZZ = 5,
    /// `MX`: mass times the x of the centre of mass (kg·m).
    MX = 6,
    /// `MY`: mass times the y of the centre of mass (kg·m).
    MY = 7,
    /// `MZ`: mass times the z of the centre of mass (kg·m).
    MZ = 8,
    /// `M`: mass (kg).
    M = 9,
    /// `Ia`: rotor inertia of the joint's actuator.
    Ia = 10,
}

/// The id of parameter `kind` of link `link` (0-based over the moving links).
pub fn id(link: usize, kind: Kind) -> ParamId {
    (link * PER_LINK + kind as usize) as ParamId
}

/// The link (0-based) of parameter `id`.
pub(crate) fn link_of(id: ParamId) -> usize {
    usize::from(id) / PER_LINK
}

/// The index in [`KINDS`] of parameter `id`'s kind.
pub fn kind_index(id: ParamId) -> usize {
    usize::from(id) % PER_LINK
}

/// `XX1`, `MZ3`, `Ia6` (links numbered from 1).
pub fn name(id: ParamId) -> String {
    format!("{}{}", KINDS[kind_index(id)], link_of(id) + 1)
}

/// Parses a standard name (`XX1`) back to its id, given the number of links.
pub fn parse(name: &str, links: usize) -> Option<ParamId> {
    // longest kinds first so that "MX" is not read as "M"
    let mut kinds: Vec<(usize, &str)> = KINDS.iter().copied().enumerate().collect();
    kinds.sort_by_key(|(_, k)| std::cmp::Reverse(k.len()));
    for (k, prefix) in kinds {
        if let Some(rest) = name.strip_prefix(prefix) {
            let link: usize = rest.parse().ok()?;
            if link >= 1 && link <= links {
                return Some(((link - 1) * PER_LINK + k) as ParamId);
            }
            return None;
        }
    }
    None
}
