//! Which shape category a furniture model belongs to, judged by its English name.

/// Words that name each category, singular and plural. A name's head noun is its last word
/// found here ("table lamp" is a lamp, "bedside table" a table).
const WORDS: &[(&str, &[&str])] = &[
    (
        "chair",
        &[
            "chair",
            "chairs",
            "armchair",
            "armchairs",
            "stool",
            "stools",
        ],
    ),
    (
        "sofa",
        &["sofa", "sofas", "couch", "couches", "settee", "loveseat"],
    ),
    ("bed", &["bed", "beds", "bunk"]),
    ("table", &["table", "tables", "desk", "desks"]),
    ("lamp", &["lamp", "lamps", "chandelier", "lampshade"]),
    ("bench", &["bench", "benches"]),
    (
        "cabinet",
        &[
            "cabinet",
            "cabinets",
            "wardrobe",
            "cupboard",
            "dresser",
            "bookcase",
            "bookshelf",
            "shelf",
            "shelves",
            "sideboard",
            "drawers",
        ],
    ),
];

/// Words that make a name a group of objects rather than one ("table and chairs").
const GROUP_WORDS: &[&str] = &["and", "with", "set", "group"];

/// The furniture categories an import can keep, in [`furniture_category`]'s naming.
pub const FURNITURE_CATEGORIES: [&str; 7] =
    ["chair", "sofa", "bed", "table", "lamp", "bench", "cabinet"];

/// The category of a model named `name` (chair, sofa, bed, table, lamp, bench or cabinet), or
/// `None` when no category word appears, or when the name joins objects of two categories.
pub fn furniture_category(name: &str) -> Option<&'static str> {
    let lower = name.to_lowercase();
    let words: Vec<&str> = lower
        .split(|c: char| !c.is_alphabetic())
        .filter(|w| !w.is_empty())
        .collect();
    let category_of = |w: &str| {
        WORDS
            .iter()
            .find(|(_, list)| list.contains(&w))
            .map(|(c, _)| *c)
    };
    let found: Vec<&'static str> = words.iter().filter_map(|w| category_of(w)).collect();
    let head = *found.last()?;
    let mixed = found.iter().any(|&c| c != head);
    let grouped = words.iter().any(|w| GROUP_WORDS.contains(w)) || lower.contains('&');
    if mixed && grouped {
        return None;
    }
    Some(head)
}

#[cfg(test)]
mod tests {
    use super::furniture_category;

    #[test]
    fn head_nouns_decide() {
        assert_eq!(furniture_category("Armchair"), Some("chair"));
        assert_eq!(furniture_category("Bar stool"), Some("chair"));
        assert_eq!(furniture_category("Table lamp"), Some("lamp"));
        assert_eq!(furniture_category("Bedside table"), Some("table"));
        assert_eq!(furniture_category("Sofa bed"), Some("bed"));
        assert_eq!(furniture_category("Round table"), Some("table"));
        assert_eq!(furniture_category("Table and chairs"), None);
        assert_eq!(furniture_category("Desk with chair"), None);
        assert_eq!(furniture_category("Wheelchair"), None);
        assert_eq!(furniture_category("Washbasin"), None);
        assert_eq!(furniture_category("Chest of drawers"), Some("cabinet"));
    }
}
