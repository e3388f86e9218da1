//! The live knowledge base that the rest of the system links. Not written yet: it will hold
//! columnar instance tables, daemons, knowledge acquisition, saving and loading, explanations,
//! live recompilation and the domain-independent goal lifecycle.
