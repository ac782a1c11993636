"""Language module accuracies with the simulated partner's grammar (Figs. 9, 10, 12).

For each seed: a partner session of random steps (pick up an object, do a few motions, clean it
up; the partner of :mod:`cogarch.tabletop.world.partner` rewards and speaks one or two utterances),
synthetic vision histograms (one feature block per category), one-hot motion and reward. The
mMLDA is learnt with the language module (model 1) and without the BHMM (model 2) on the same
data by Algorithm 1; then

- POS: many-to-one accuracy of the BHMM states against the lexicon's word classes (object
  noun, verb, evaluation, attribute, and each function word its own class);
- understanding (Fig. 12): object / motion / reward accuracy on the 24 sentences of Table 2;
- generation (Fig. 10): for a fresh session's observations, the share of grammatical sentences
  and the object / motion / reward counts correct / wrong / missing (the experiment's judge,
  ``cogarch.tabletop.experiment.evaluate.judge``).

    python benchmarks/language_accuracy.py [--seeds 5] [--steps 300] [--json]
"""

from __future__ import annotations

import argparse
import json
import time
import warnings
from collections import Counter

import numpy as np

from cogarch.agent_config import SamplerConfig, TopConfig
from cogarch.concepts import ConceptSpec, MultilayerMLDA
from cogarch.inference import category_names, describe, understand
from cogarch.language import BHMM, Language, UnknownWordsWarning, Vocabulary
from cogarch.tabletop.experiment.evaluate import judge
from cogarch.tabletop.names import CATEGORIES, CONCEPTS, MOTIONS, REWARD_SIGNS, reward_sign
from cogarch.tabletop.world.lexicon import LEXICON, parse, table2_sentences
from cogarch.tabletop.world.partner import Partner
from cogarch.tabletop.world.recognizer import VOCABULARY

SENSOR_WEIGHT, WORD_WEIGHT = 50.0, 20.0
LABELS = {"motion": MOTIONS, "reward": REWARD_SIGNS}
MARKS = ("correct", "wrong", "missing")


def session(n_steps: int, seed: int) -> list[tuple[str, str, str, list[str]]]:
    """(category, motion, reward sign, utterances) of ``n_steps`` partner steps."""
    rng = np.random.default_rng(seed)
    partner = Partner(random_state=seed)
    steps: list = []
    held: str | None = None
    done: list[str] = []
    while len(steps) < n_steps:
        if held is None:
            held, motion, holding = CATEGORIES[rng.integers(4)], "pick_up", False
        else:
            motion, holding = MOTIONS[rng.integers(1, 4)], True
        feedback = partner.react(held, motion, holding, done)
        steps.append((held, motion, reward_sign(feedback.reward), list(feedback.utterances)))
        if motion == "clean_up":
            held, done = None, []
        elif holding:
            done.append(motion)
    return steps


def observations(steps: list, seed: int) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    vision = np.zeros((len(steps), 32))
    for j, (category, *_) in enumerate(steps):
        concentration = np.full(32, 0.2)
        concentration[8 * CATEGORIES.index(category) :][:8] = 3.0
        vision[j] = rng.multinomial(100, rng.dirichlet(concentration))
    return {
        "vision": vision,
        "motion": np.eye(4)[[MOTIONS.index(m) for _, m, _, _ in steps]],
        "reward": np.eye(3)[[REWARD_SIGNS.index(r) for _, _, r, _ in steps]],
    }


def word_classes() -> dict[str, str]:
    """Every word the robot can hear → its class (recognition errors: "misheard")."""
    classes = {w: "misheard" for w in VOCABULARY}
    classes |= {w: w for w in LEXICON.function_words}
    attributes = (*LEXICON.colours.values(), *LEXICON.sizes.values())
    classes |= {w: "attribute" for phrase in attributes for w in phrase.split()}
    classes |= {w: "attribute" for adjectives in LEXICON.attributes.values() for w in adjectives}
    classes |= {w: "object" for nouns in LEXICON.objects.values() for n in nouns for w in n.split()}
    verbs = (forms for lexemes in LEXICON.verbs.values() for forms in lexemes)
    classes |= {w: "verb" for forms in verbs for w in forms.values()}
    return classes | {w: "evaluation" for heads in LEXICON.evaluations.values() for w in heads}


def run(seed: int, n_steps: int) -> dict:
    steps = session(n_steps, seed)
    vocabulary = Vocabulary(VOCABULARY)
    concepts = {
        "object": ConceptSpec(4, ("vision", "words"), (SENSOR_WEIGHT, WORD_WEIGHT)),
        "motion": ConceptSpec(4, ("motion", "words"), (SENSOR_WEIGHT, WORD_WEIGHT)),
        "reward": ConceptSpec(3, ("reward", "words"), (SENSOR_WEIGHT, WORD_WEIGHT)),
    }
    out: dict = {}
    for name, bhmm in (("model1", BHMM(concepts=CONCEPTS, random_state=seed)), ("model2", None)):
        start = time.perf_counter()
        language = Language(vocabulary, bhmm=bhmm, refit_episodes=0)  # online from round 1
        words = language.learn([utterances for *_, utterances in steps])
        model = MultilayerMLDA(
            concepts,
            top=TopConfig(weight=SENSOR_WEIGHT),
            sampler=SamplerConfig(n_init=1),
            random_state=seed,
            n_jobs=1,
        )
        model.fit({**observations(steps, seed + 100), "words": words}, couplings=[language])
        learn_s = time.perf_counter() - start
        names = {"object": category_names(model.posteriors()["object"], [c for c, *_ in steps])}
        table = table2_sentences()
        results = understand(model, language, [s for s, *_ in table], names, LABELS)
        out[name] = {
            concept: float(
                np.mean([r[concept].label == t[i] for r, t in zip(results, table, strict=True)])
            )  # fmt: skip
            for i, concept in enumerate(("object", "motion", "reward"), start=1)
        } | {"learn_s": round(learn_s, 2)}
        if bhmm is None:
            continue
        classes = word_classes()
        gold = np.array([classes[vocabulary.word(w)] for w in np.concatenate(language.sequences_)])
        states = np.concatenate(bhmm.state_sequences_)
        hits = sum(Counter(gold[states == s]).most_common(1)[0][1] for s in set(states.tolist()))
        out[name]["pos_many_to_one"] = hits / gold.size
        test = [step for step in session(60, seed + 1000) if step[3]]  # steps the partner spoke
        descriptions = describe(model, language, observations(test, seed + 2000), random_state=0)
        judged = [
            judge(d.sentence, dict(zip(CONCEPTS, step[:3], strict=True)), parse)
            for d, step in zip(descriptions, test, strict=True)
        ]
        out[name]["generation"] = {
            "n": len(test),
            "grammatical": sum(j["grammatical"] for j in judged),
        } | {c: {k: sum(j[c] == k for j in judged) for k in MARKS} for c in CONCEPTS}
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--steps", type=int, default=300)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    warnings.simplefilter("ignore", UnknownWordsWarning)
    results = {seed: run(seed, args.steps) for seed in range(args.seeds)}
    if args.json:
        print(json.dumps(results, indent=1))
        return
    for seed, r in results.items():
        m1, m2, gen = r["model1"], r["model2"], r["model1"]["generation"]
        print(
            f"seed {seed}: POS {m1['pos_many_to_one']:.3f} | understanding O/M/R model 1 "
            f"{m1['object']:.2f}/{m1['motion']:.2f}/{m1['reward']:.2f}, model 2 "
            f"{m2['object']:.2f}/{m2['motion']:.2f}/{m2['reward']:.2f} | generation "
            f"grammatical {gen['grammatical']}/{gen['n']}, correct O/M/R "
            f"{gen['object']['correct']}/{gen['motion']['correct']}/{gen['reward']['correct']}, "
            f"wrong {gen['object']['wrong']}/{gen['motion']['wrong']}/{gen['reward']['wrong']}"
        )


if __name__ == "__main__":
    main()
