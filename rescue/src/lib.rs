//! The rescue domain. Not written yet: it will hold RCRS map and scenario loading, a city
//! generator, the disaster simulator, perception and radio, the command centre, agents, PDDL
//! planning and the trainer's web interface.
