"""The paper's tabletop task: one user of the platform's public API.

The simulated world (:mod:`.world`), the partner and its lexicon, the Japanese tokenizer and
inflection (:mod:`.language`), the hand's rules, planning and instructions (:mod:`.planning`),
the experiment protocol with its evaluations and report (:mod:`.experiment`) and teaching by a
person (:mod:`.teach`). Nothing in the platform (``cogarch`` outside this package) imports it;
the command line, above both, composes them (docs/architecture.md, "Two layers").
"""
