//! No module of a crate depends on itself through other modules of the same crate: the module
//! graph of every library and binary of the workspace has no ring. A ring means neither side
//! can be understood, tested or moved without the other, so it is a layering error.
//!
//! Module A depends on module B when code in A names an item defined in B: through a private
//! `use`, or through a path written in code (types, expressions, patterns, impls, macros whose
//! body parses, and `a::b` token runs in those that do not). A path is resolved like rustc
//! does it, through `use` renames, re-exports and globs, to the module that defines the item,
//! so a `pub use` only passes names on and is never an edge by itself. A `mod child;`
//! declaration is not an edge either, and `#[cfg(test)]` code is skipped: unit tests import
//! their parent by nature.
//!
//! Method calls cannot be resolved without types, so they are not edges: a module that only
//! calls methods another module implements on its type (as `check` calls those its children
//! implement on `Checker`) is not seen to depend on it. Guessing by method name would report
//! false rings, since names like `len` or `contains` are everywhere.

use proc_macro2::{Spacing, TokenStream, TokenTree};
use std::collections::{BTreeMap, HashSet};
use std::path::{Path, PathBuf};
use syn::punctuated::Punctuated;
use syn::visit::{self, Visit};
use syn::{Attribute, Block, Expr, Item, Macro, Meta, Stmt, UseTree, Visibility};

type ModId = usize;

/// A name a `use` binds (`None` for a glob) to the path it was imported from.
struct Import {
    path: Vec<String>,
    name: Option<String>,
    public: bool,
    line: usize,
}

#[derive(Default)]
struct Module {
    path: Vec<String>,
    file: PathBuf,
    parent: Option<ModId>,
    items: BTreeMap<String, bool>,
    children: BTreeMap<String, (ModId, bool)>,
    /// Module-level imports first, then those inside function bodies.
    imports: Vec<Import>,
    refs: Vec<(Vec<String>, usize)>,
}

/// What a path names: a module, or an item defined in a module.
#[derive(Clone, Copy)]
enum Target {
    Module(ModId),
    Item(ModId),
}

struct Crate {
    label: String,
    mods: Vec<Module>,
}

/// A strongly connected component of the module graph: its shortest ring through its first
/// module, the other modules in it, and every edge inside it with one place that makes it.
struct Ring {
    label: String,
    walk: Vec<String>,
    others: Vec<String>,
    edges: Vec<(String, String, String)>,
}

impl std::fmt::Display for Ring {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        writeln!(f, "{}: {}", self.label, self.walk.join(" -> "))?;
        if !self.others.is_empty() {
            writeln!(f, "    also in this ring: {}", self.others.join(", "))?;
        }
        for (from, to, at) in &self.edges {
            writeln!(f, "    {from} -> {to}  {at}")?;
        }
        Ok(())
    }
}

fn is_pub(vis: &Visibility) -> bool {
    !matches!(vis, Visibility::Inherited)
}

fn line(span: proc_macro2::Span) -> usize {
    span.start().line
}

/// `#[test]`, `#[cfg(test)]` and `#[cfg(all(.., test, ..))]` code is not architecture.
fn test_only(attrs: &[Attribute]) -> bool {
    fn is_test(meta: &Meta) -> bool {
        match meta {
            Meta::Path(p) => p.is_ident("test"),
            Meta::List(l) if l.path.is_ident("all") => l
                .parse_args_with(Punctuated::<Meta, syn::Token![,]>::parse_terminated)
                .is_ok_and(|all| all.iter().any(is_test)),
            _ => false,
        }
    }
    attrs
        .iter()
        .any(|a| a.path().is_ident("test") || a.path().is_ident("cfg") && a.parse_args().is_ok_and(|m| is_test(&m)))
}

fn attrs(item: &Item) -> &[Attribute] {
    match item {
        Item::Const(i) => &i.attrs,
        Item::Enum(i) => &i.attrs,
        Item::Fn(i) => &i.attrs,
        Item::Impl(i) => &i.attrs,
        Item::Macro(i) => &i.attrs,
        Item::Mod(i) => &i.attrs,
        Item::Static(i) => &i.attrs,
        Item::Struct(i) => &i.attrs,
        Item::Trait(i) => &i.attrs,
        Item::Type(i) => &i.attrs,
        Item::Union(i) => &i.attrs,
        Item::Use(i) => &i.attrs,
        _ => &[],
    }
}

/// The name an item defines and whether it is visible outside its module.
fn defines(item: &Item) -> Option<(String, bool)> {
    let (ident, vis) = match item {
        Item::Const(i) => (&i.ident, &i.vis),
        Item::Enum(i) => (&i.ident, &i.vis),
        Item::Fn(i) => (&i.sig.ident, &i.vis),
        Item::Static(i) => (&i.ident, &i.vis),
        Item::Struct(i) => (&i.ident, &i.vis),
        Item::Trait(i) => (&i.ident, &i.vis),
        Item::Type(i) => (&i.ident, &i.vis),
        Item::Union(i) => (&i.ident, &i.vis),
        Item::Macro(i) => return i.ident.as_ref().map(|i| (i.to_string(), true)),
        _ => return None,
    };
    Some((ident.to_string(), is_pub(vis)))
}

fn flatten(tree: &UseTree, prefix: &mut Vec<String>, public: bool, out: &mut Vec<Import>) {
    let mut leaf = |prefix: &[String], ident: &syn::Ident, name: Option<String>| {
        let mut path = prefix.to_vec();
        if ident != "self" {
            path.push(ident.to_string());
        }
        let name = name.or_else(|| path.last().cloned());
        out.push(Import { path, name, public, line: line(ident.span()) });
    };
    match tree {
        UseTree::Path(p) => {
            prefix.push(p.ident.to_string());
            flatten(&p.tree, prefix, public, out);
            prefix.pop();
        }
        UseTree::Name(n) => leaf(prefix, &n.ident, None),
        UseTree::Rename(r) => leaf(prefix, &r.ident, Some(r.rename.to_string())),
        UseTree::Glob(g) => {
            out.push(Import { path: prefix.clone(), name: None, public, line: line(g.star_token.span) })
        }
        UseTree::Group(g) => g.items.iter().for_each(|t| flatten(t, prefix, public, out)),
    }
}

fn flatten_use(u: &syn::ItemUse, out: &mut Vec<Import>) {
    // `use ::x` names another crate.
    let mut prefix = if u.leading_colon.is_some() { vec!["::".to_string()] } else { vec![] };
    flatten(&u.tree, &mut prefix, is_pub(&u.vis), out);
}

/// The paths written in one module's items, and the `use`s and items inside function bodies,
/// which rustc scopes to the block but which name the same things.
#[derive(Default)]
struct Refs {
    paths: Vec<(Vec<String>, usize)>,
    imports: Vec<Import>,
    items: Vec<String>,
}

impl Refs {
    /// Unparseable macro bodies: every `a::b::c` run of tokens is a path.
    fn scan(&mut self, tokens: TokenStream) {
        let tts: Vec<TokenTree> = tokens.into_iter().collect();
        let colons = |j: usize| {
            matches!((&tts.get(j), &tts.get(j + 1)), (Some(TokenTree::Punct(a)), Some(TokenTree::Punct(b)))
                if a.as_char() == ':' && a.spacing() == Spacing::Joint && b.as_char() == ':')
        };
        let mut i = 0;
        while i < tts.len() {
            match &tts[i] {
                TokenTree::Group(g) => self.scan(g.stream()),
                TokenTree::Ident(first) => {
                    let mut segments = vec![first.to_string()];
                    while colons(i + 1) {
                        let Some(TokenTree::Ident(next)) = tts.get(i + 3) else { break };
                        segments.push(next.to_string());
                        i += 3;
                    }
                    if segments.len() > 1 {
                        self.paths.push((segments, line(first.span())));
                    }
                }
                _ => {}
            }
            i += 1;
        }
    }
}

impl<'a> Visit<'a> for Refs {
    fn visit_path(&mut self, p: &'a syn::Path) {
        if p.leading_colon.is_none() {
            self.paths
                .push((p.segments.iter().map(|s| s.ident.to_string()).collect(), line(p.segments[0].ident.span())));
        }
        visit::visit_path(self, p);
    }
    fn visit_attribute(&mut self, _: &'a Attribute) {}
    fn visit_vis_restricted(&mut self, _: &'a syn::VisRestricted) {}
    fn visit_stmt(&mut self, s: &'a Stmt) {
        if let Stmt::Item(item) = s {
            if test_only(attrs(item)) {
                return;
            }
            match item {
                Item::Use(u) => return flatten_use(u, &mut self.imports),
                Item::Mod(_) => return,
                _ => self.items.extend(defines(item).map(|(name, _)| name)),
            }
        }
        visit::visit_stmt(self, s);
    }
    fn visit_macro(&mut self, m: &'a Macro) {
        self.visit_path(&m.path);
        if m.path.is_ident("macro_rules") {
            return;
        }
        if let Ok(exprs) = m.parse_body_with(Punctuated::<Expr, syn::Token![,]>::parse_terminated) {
            exprs.iter().for_each(|e| self.visit_expr(e));
        } else if let Ok(stmts) = m.parse_body_with(Block::parse_within) {
            stmts.iter().for_each(|s| self.visit_stmt(s));
        } else {
            self.scan(m.tokens.clone());
        }
    }
}

impl Crate {
    fn load(label: String, root: &Path) -> Crate {
        let mut krate = Crate { label, mods: Vec::new() };
        krate.add(None, root, root.parent().unwrap(), false, &parse(root).items);
        krate
    }

    /// Adds a module of `items`, declared in `parent` as (id, name, public), which lie in
    /// `file`, `inline` in it or not; `dir` is where the files of its `mod x;` are.
    fn add(&mut self, parent: Option<(ModId, &str, bool)>, file: &Path, dir: &Path, inline: bool, items: &[Item]) {
        let id = self.mods.len();
        let mut path = Vec::new();
        if let Some((p, name, public)) = parent {
            path = [self.mods[p].path.clone(), vec![name.to_string()]].concat();
            self.mods[p].children.insert(name.to_string(), (id, public));
        }
        self.mods.push(Module { path, file: file.to_path_buf(), parent: parent.map(|p| p.0), ..Module::default() });
        let mut refs = Refs::default();
        for item in items.iter().filter(|i| !test_only(attrs(i))) {
            match item {
                Item::Mod(m) => {
                    let child = m.ident.to_string();
                    let declared = Some((id, child.as_str(), is_pub(&m.vis)));
                    let at = m.attrs.iter().find(|a| a.path().is_ident("path")).map(|a| match &a.meta {
                        Meta::NameValue(syn::MetaNameValue {
                            value: Expr::Lit(syn::ExprLit { lit: syn::Lit::Str(s), .. }),
                            ..
                        }) => s.value(),
                        _ => panic!("{}: unreadable #[path]", file.display()),
                    });
                    if let Some((_, content)) = &m.content {
                        self.add(declared, file, &dir.join(&child), true, content);
                    } else if let Some(at) = at {
                        let f = if inline { dir } else { file.parent().unwrap() }.join(at);
                        self.add(declared, &f, f.parent().unwrap(), false, &parse(&f).items);
                    } else {
                        let flat = dir.join(format!("{child}.rs"));
                        let f = if flat.exists() { flat } else { dir.join(&child).join("mod.rs") };
                        self.add(declared, &f, &dir.join(&child), false, &parse(&f).items);
                    }
                }
                Item::Use(u) => flatten_use(u, &mut self.mods[id].imports),
                _ => {
                    if let Some((name, public)) = defines(item) {
                        self.mods[id].items.insert(name, public);
                    }
                    refs.visit_item(item);
                }
            }
        }
        let module = &mut self.mods[id];
        module.refs = refs.paths;
        module.imports.extend(refs.imports);
        for name in refs.items {
            module.items.entry(name).or_insert(false);
        }
    }

    fn within(&self, mut m: ModId, ancestor: ModId) -> bool {
        loop {
            if m == ancestor {
                return true;
            }
            match self.mods[m].parent {
                Some(p) => m = p,
                None => return false,
            }
        }
    }

    /// What `name` means in module `m`, seen from module `from`: `None` when nothing in the
    /// crate binds it, `Some(None)` when it is bound to something outside the crate. `seen`
    /// holds the lookups under way, so that glob imports of each other end.
    fn lookup(&self, m: ModId, name: &str, from: ModId, seen: &mut HashSet<(ModId, String)>) -> Option<Option<Target>> {
        if !seen.insert((m, name.to_string())) {
            return None;
        }
        let found = self.lookup_in(m, name, from, seen);
        seen.remove(&(m, name.to_string()));
        found
    }

    fn lookup_in(
        &self,
        m: ModId,
        name: &str,
        from: ModId,
        seen: &mut HashSet<(ModId, String)>,
    ) -> Option<Option<Target>> {
        let module = &self.mods[m];
        let visible = |public: bool| public || self.within(from, m);
        if module.items.get(name).is_some_and(|&p| visible(p)) {
            return Some(Some(Target::Item(m)));
        }
        if let Some(&(child, _)) = module.children.get(name).filter(|(_, p)| visible(*p)) {
            return Some(Some(Target::Module(child)));
        }
        if let Some(import) = module.imports.iter().find(|i| i.name.as_deref() == Some(name) && visible(i.public)) {
            return Some(self.resolve(m, &import.path, seen));
        }
        for import in module.imports.iter().filter(|i| i.name.is_none() && visible(i.public)) {
            if let Some(Target::Module(glob)) = self.resolve(m, &import.path, seen) {
                if let found @ Some(Some(_)) = self.lookup(glob, name, m, seen) {
                    return found;
                }
            }
        }
        None
    }

    /// The module a path written in module `from` resolves into, if it is of this crate.
    fn resolve(&self, from: ModId, path: &[String], seen: &mut HashSet<(ModId, String)>) -> Option<Target> {
        let (first, rest) = path.split_first()?;
        let mut at = match first.as_str() {
            "crate" => Target::Module(0),
            "self" => Target::Module(from),
            "super" => Target::Module(self.mods[from].parent?),
            "::" | "Self" => return None,
            name => self.lookup(from, name, from, seen)??,
        };
        for segment in rest {
            let Target::Module(m) = at else { break };
            at = match segment.as_str() {
                "super" => Target::Module(self.mods[m].parent?),
                // Items made by macros are not seen; a name the module does not bind is its own.
                name => self.lookup(m, name, from, seen).unwrap_or(Some(Target::Item(m)))?,
            };
        }
        Some(at)
    }

    fn name(&self, m: ModId) -> String {
        if m == 0 {
            "crate".to_string()
        } else {
            self.mods[m].path.join("::")
        }
    }

    /// Each dependency of one module on another, with the first place that makes it.
    fn edges(&self, root: &Path) -> BTreeMap<(ModId, ModId), String> {
        let mut edges = BTreeMap::new();
        for (m, module) in self.mods.iter().enumerate() {
            let file = module.file.strip_prefix(root).unwrap_or(&module.file).display().to_string();
            let imports = module.imports.iter().filter(|i| !i.public).map(|i| (&i.path, i.line));
            let mut uses: Vec<_> = imports.chain(module.refs.iter().map(|(p, l)| (p, *l))).collect();
            uses.sort_by_key(|&(_, line)| line);
            for (path, line) in uses {
                if let Some(Target::Item(to)) = self.resolve(m, path, &mut HashSet::new()) {
                    if to != m {
                        edges.entry((m, to)).or_insert_with(|| format!("{file}:{line}"));
                    }
                }
            }
        }
        edges
    }

    fn rings(&self, root: &Path) -> Vec<Ring> {
        let edges = self.edges(root);
        let mut next = vec![Vec::new(); self.mods.len()];
        for &(a, b) in edges.keys() {
            next[a].push(b);
        }
        let mut rings = Vec::new();
        for component in components(&next).into_iter().filter(|c| c.len() > 1) {
            let inside = |m: &ModId| component.contains(m);
            let mut members = component.clone();
            members.sort_by_key(|&m| self.name(m));
            // The shortest ring through the first module by name stands for the component.
            let mut walk = vec![members[0]];
            walk.extend(shortest(&next, members[0], members[0], &inside));
            let others = members.iter().filter(|m| !walk.contains(m)).map(|&m| self.name(m)).collect();
            let mut ring_edges: Vec<_> = edges
                .iter()
                .filter(|((a, b), _)| inside(a) && inside(b))
                .map(|(&(a, b), at)| (self.name(a), self.name(b), at.clone()))
                .collect();
            ring_edges.sort();
            let walk = walk.into_iter().map(|m| self.name(m)).collect();
            rings.push(Ring { label: self.label.clone(), walk, others, edges: ring_edges });
        }
        rings.sort_by(|a, b| a.walk.cmp(&b.walk));
        rings
    }
}

/// Kosaraju's strongly connected components: the modules in the order a depth-first search
/// finishes them, then, from the last finished on, what the reversed graph still reaches.
fn components(next: &[Vec<ModId>]) -> Vec<Vec<ModId>> {
    fn finish(next: &[Vec<ModId>], v: ModId, seen: &mut [bool], order: &mut Vec<ModId>) {
        if !std::mem::replace(&mut seen[v], true) {
            next[v].iter().for_each(|&w| finish(next, w, seen, order));
            order.push(v);
        }
    }
    let mut back = vec![Vec::new(); next.len()];
    for (v, targets) in next.iter().enumerate() {
        targets.iter().for_each(|&w| back[w].push(v));
    }
    let (mut seen, mut order) = (vec![false; next.len()], Vec::new());
    (0..next.len()).for_each(|v| finish(next, v, &mut seen, &mut order));
    let mut seen = vec![false; next.len()];
    let mut found = Vec::new();
    for &v in order.iter().rev() {
        let mut component = Vec::new();
        finish(&back, v, &mut seen, &mut component);
        found.push(component);
    }
    found
}

/// The modules after `from` on a shortest path to `to` that stays inside a component.
fn shortest(next: &[Vec<ModId>], from: ModId, to: ModId, inside: &dyn Fn(&ModId) -> bool) -> Vec<ModId> {
    let mut before = vec![None; next.len()];
    let mut queue = std::collections::VecDeque::from([from]);
    while let Some(v) = queue.pop_front() {
        for &w in next[v].iter().filter(|w| inside(w)) {
            if before[w].is_none() {
                before[w] = Some(v);
                queue.push_back(w);
            }
        }
    }
    let mut path = vec![to];
    while let Some(v) = before[*path.last().unwrap()].filter(|&v| v != from) {
        path.push(v);
    }
    path.reverse();
    path
}

fn read(file: &Path) -> String {
    std::fs::read_to_string(file).unwrap_or_else(|e| panic!("{}: {e}", file.display()))
}

fn parse(file: &Path) -> syn::File {
    syn::parse_file(&read(file)).unwrap_or_else(|e| panic!("{}: {e}", file.display()))
}

fn read_toml(file: &Path) -> toml::Table {
    read(file).parse().unwrap_or_else(|e| panic!("{}: {e}", file.display()))
}

/// The library and binary roots of every member of the workspace at `root`, labelled.
fn crate_roots(root: &Path) -> Vec<(String, PathBuf)> {
    let manifest = read_toml(&root.join("Cargo.toml"));
    let members = manifest.get("workspace").and_then(|w| w.get("members")).and_then(|m| m.as_array());
    let mut dirs = Vec::new();
    for member in members.into_iter().flatten().filter_map(|m| m.as_str()) {
        match member.strip_suffix("/*") {
            Some(parent) => {
                let entries = std::fs::read_dir(root.join(parent)).into_iter().flatten().flatten();
                dirs.extend(entries.map(|e| e.path()).filter(|d| d.join("Cargo.toml").exists()));
            }
            None => dirs.push(root.join(member)),
        }
    }
    dirs.sort();
    let mut roots = Vec::new();
    for dir in dirs {
        let package = read_toml(&dir.join("Cargo.toml"));
        let name = package.get("package").and_then(|p| p.get("name")).and_then(|n| n.as_str()).unwrap_or("?");
        let lib = package.get("lib").and_then(|l| l.get("path")).and_then(|p| p.as_str()).unwrap_or("src/lib.rs");
        roots.push((name.to_string(), dir.join(lib)));
        // Declared binaries first, then the ones Cargo finds by itself.
        let mut bins = Vec::new();
        for bin in package.get("bin").and_then(|b| b.as_array()).into_iter().flatten() {
            let Some(bin_name) = bin.get("name").and_then(|n| n.as_str()) else { continue };
            let path = bin.get("path").and_then(|p| p.as_str()).map(str::to_string);
            bins.push((bin_name.to_string(), dir.join(path.unwrap_or(format!("src/bin/{bin_name}.rs")))));
        }
        bins.push((name.to_string(), dir.join("src/main.rs")));
        let mut found: Vec<PathBuf> =
            std::fs::read_dir(dir.join("src/bin")).into_iter().flatten().flatten().map(|e| e.path()).collect();
        found.sort();
        for path in found {
            let bin_name = path.file_stem().unwrap().to_string_lossy().into_owned();
            bins.push((bin_name, if path.is_dir() { path.join("main.rs") } else { path }));
        }
        for (bin_name, path) in bins {
            if !roots.iter().any(|(_, known)| *known == path) {
                roots.push((format!("{name} (bin {bin_name})"), path));
            }
        }
    }
    roots.retain(|(_, file)| file.is_file() && file.extension().is_some_and(|e| e == "rs"));
    roots
}

/// Every ring of every crate of the workspace at `root`.
fn rings(root: &Path) -> Vec<Ring> {
    crate_roots(root).into_iter().flat_map(|(label, file)| Crate::load(label, &file).rings(root)).collect()
}

#[test]
fn no_module_cycles_in_the_workspace() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let rings = rings(root);
    let report: String = rings.iter().map(|r| r.to_string()).collect();
    assert!(rings.is_empty(), "{} module ring(s); each lists every import inside it:\n{report}", rings.len());
}

/// The rings of a fixture workspace of one crate, `fx`, at `nested/fx`.
fn fixture(files: &[(&str, &str)]) -> Vec<Ring> {
    let dir = tempfile::tempdir().unwrap();
    let crate_dir = dir.path().join("nested/fx");
    std::fs::write(dir.path().join("Cargo.toml"), "[workspace]\nmembers = [\"nested/fx\"]\n").unwrap();
    std::fs::create_dir_all(crate_dir.join("src")).unwrap();
    std::fs::write(crate_dir.join("Cargo.toml"), "[package]\nname = \"fx\"\n").unwrap();
    for (path, text) in files {
        let file = crate_dir.join("src").join(path);
        std::fs::create_dir_all(file.parent().unwrap()).unwrap();
        std::fs::write(file, text).unwrap();
    }
    rings(dir.path())
}

fn walks(rings: &[Ring]) -> Vec<String> {
    rings.iter().map(|r| format!("{}: {}", r.label, r.walk.join(" -> "))).collect()
}

#[test]
fn a_direct_cycle_is_found_with_its_places() {
    let files = [
        ("lib.rs", "mod a;\nmod b;\n"),
        ("a.rs", "use crate::b::B;\npub struct A(B);\n"),
        ("b.rs", "pub struct B;\nfn f() {\n    let _ = std::mem::size_of::<super::a::A>();\n}\n"),
    ];
    let rings = fixture(&files);
    assert_eq!(walks(&rings), ["fx: a -> b -> a"]);
    let places = "    a -> b  nested/fx/src/a.rs:1\n    b -> a  nested/fx/src/b.rs:3\n";
    assert_eq!(rings[0].to_string(), format!("fx: a -> b -> a\n{places}"));
}

#[test]
fn a_ring_through_three_modules_is_found() {
    let files = [
        ("lib.rs", "pub mod a;\nmod b;\nmod c { pub fn c() { crate::a::a() } }\nmod d;\n"),
        ("a.rs", "use crate::b;\npub fn a() { b::b() }\n"),
        ("b.rs", "pub fn b() { my_macro!(super::c::c()) }\n"),
        ("d.rs", "pub fn d() { crate::a::a() }\n"),
    ];
    assert_eq!(walks(&fixture(&files)), ["fx: a -> b -> c -> a"]);
}

#[test]
fn re_exports_and_globs_resolve_to_the_defining_module() {
    let files = [
        ("lib.rs", "mod batch;\nmod jit;\n"),
        (
            "jit/mod.rs",
            "mod form;\nmod translate;\npub use self::form::*;\npub use translate::Column;\n\
             use crate::batch::Batch;\npub fn compile(_: Batch) -> Column { translate::make() }\n",
        ),
        ("jit/form.rs", "pub enum Form { A }\n"),
        (
            "jit/translate.rs",
            "use super::*;\npub struct Column(pub Form);\npub fn make() -> Column { Column(Form::A) }\n",
        ),
        (
            "batch.rs",
            "use crate::jit;\nuse crate::jit::Column;\npub struct Batch;\n\
             pub fn f(_: Column, _: jit::Column) -> crate::jit::Form { todo!() }\n",
        ),
    ];
    assert_eq!(walks(&fixture(&files)), Vec::<String>::new());
}

#[test]
fn a_parent_and_its_child_can_form_a_ring() {
    let files = [
        ("lib.rs", "pub mod sim;\n"),
        ("sim/mod.rs", "mod world;\npub struct Params;\npub fn step() { world::tick() }\n"),
        ("sim/world.rs", "use super::Params;\npub fn tick() { let _ = Params; }\n"),
    ];
    assert_eq!(walks(&fixture(&files)), ["fx: sim -> sim::world -> sim"]);
}

#[test]
fn test_code_is_not_architecture() {
    let files = [
        ("lib.rs", "mod a;\nmod b;\n"),
        ("a.rs", "pub fn a() {}\n#[cfg(test)]\nmod tests {\n    use crate::b::helper;\n}\n"),
        (
            "b.rs",
            "use crate::a::a;\npub fn helper() { a() }\n#[cfg(test)]\nmod tests;\n#[test]\nfn t() { crate::a::a() }\n",
        ),
    ];
    assert_eq!(walks(&fixture(&files)), Vec::<String>::new());
}
