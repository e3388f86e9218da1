//! Syntax: tokens, the tree, the parser, the layout rule of `else`, and comments.

pub mod ast;
mod comments;
pub mod erase;
pub mod layout;
pub mod lexer;
pub mod parser;
pub mod token;

pub use parser::parse;
