"""Numba kernels of the collapsed Gibbs sampler of the bigram BHMM (paper §3.4.2, Eq. A-11).

Layout: the words of all sentences are one flat ``int64`` array, ``offsets[j]:offsets[j + 1]``
being sentence j (no boundary tokens are stored); ``states`` is parallel to ``words``. State 0
is BOS, states ``1..S`` are the hidden states and ``S + 1`` is EOS. Counts:

- ``n_trans[i, j]``: transitions i → j (rows BOS and 1..S, columns 1..S and EOS);
- ``n_out[i] = Σ_j n_trans[i, j]``;
- ``n_emit[s, w]``: word w emitted by state s; ``n_state[s] = Σ_w n_emit[s, w]``.

Every successor distribution has ``S + 1`` outcomes (the S hidden states and EOS). The random
numbers are drawn by the caller from its numpy generator, so a seed fixes the whole run.

The samplers work on a subset of the sentences, ``sentences`` (indices into ``offsets``), with
the counts of all of them: the online update of :meth:`~cogarch.language.bhmm.BHMM.partial_fit`
samples the new sentences and a few earlier ones while every other sentence keeps its states.
Every token of a listed sentence is sampled, so the states of a sentence are either all free or
all fixed. No kernel allocates per token.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def state_weights(
    prev: int,
    nxt: int,
    word: int,
    n_trans: np.ndarray,
    n_out: np.ndarray,
    n_emit: np.ndarray,
    n_state: np.ndarray,
    gamma: float,
    delta: float,
    out: np.ndarray,
) -> None:
    """Unnormalised A-11 conditional of one position, written to ``out[s]`` for s = 1..S.

    With every count excluding the position (its two transitions and its emission)::

        P(s_l = s | s_-l, w) ∝ (N[p, s] + γ) / (N[p, ·] + Tγ)
                              · (N[s, n] + I[p = s = n] + γ) / (N[s, ·] + I[p = s] + Tγ)
                              · (N[s, w] + δ) / (N[s] + Vδ)

    where p, n are the neighbouring states, T = S + 1 successor outcomes and V the vocabulary
    size. The indicators make the second factor the predictive probability of s → n *after*
    p → s has been added (Goldwater & Griffiths 2007), so the product is exactly the ratio of
    collapsed joints P(s_l = s, s_-l, w) / P(s_-l, w_-l).
    """
    n_hidden = n_trans.shape[0] - 2
    t_gamma = (n_hidden + 1) * gamma
    v_delta = n_emit.shape[1] * delta
    into = 1.0 / (n_out[prev] + t_gamma)
    for s in range(1, n_hidden + 1):
        same_prev = 1.0 if s == prev else 0.0
        same_both = 1.0 if (s == prev and s == nxt) else 0.0
        out[s] = (
            (n_trans[prev, s] + gamma)
            * into
            * (n_trans[s, nxt] + same_both + gamma)
            / (n_out[s] + same_prev + t_gamma)
            * (n_emit[s, word] + delta)
            / (n_state[s] + v_delta)
        )


@njit(cache=True)
def _move(
    prev: int,
    cur: int,
    nxt: int,
    word: int,
    sign: int,
    n_trans: np.ndarray,
    n_out: np.ndarray,
    n_emit: np.ndarray,
    n_state: np.ndarray,
) -> None:
    """Add (``sign = 1``) or remove (``sign = -1``) one position's transitions and emission."""
    n_trans[prev, cur] += sign
    n_out[prev] += sign
    n_trans[cur, nxt] += sign
    n_out[cur] += sign
    n_emit[cur, word] += sign
    n_state[cur] += sign


@njit(cache=True)
def _draw(weights: np.ndarray, n_hidden: int, uniform: float) -> int:
    """The state s ∈ 1..S with ``Σ_{s' < s} w < u Σ w ≤ Σ_{s' ≤ s} w`` (inverse CDF)."""
    total = 0.0
    for s in range(1, n_hidden + 1):
        total += weights[s]
    threshold = uniform * total
    cumulative = 0.0
    for s in range(1, n_hidden + 1):
        cumulative += weights[s]
        if cumulative > threshold:
            return s
    return n_hidden


@njit(cache=True)
def gibbs_sweep(
    words: np.ndarray,
    offsets: np.ndarray,
    sentences: np.ndarray,
    states: np.ndarray,
    n_trans: np.ndarray,
    n_out: np.ndarray,
    n_emit: np.ndarray,
    n_state: np.ndarray,
    gamma: float,
    delta: float,
    uniforms: np.ndarray,
) -> None:
    """One sweep of A-11 over every position of ``sentences``, in order.

    ``uniforms`` holds one number per position swept, consumed in the same order.
    """
    n_hidden = n_trans.shape[0] - 2
    eos = n_hidden + 1
    weights = np.zeros(n_hidden + 1)
    u = 0
    for j in sentences:
        first, last = offsets[j], offsets[j + 1] - 1
        for i in range(first, last + 1):
            prev = states[i - 1] if i > first else 0
            nxt = states[i + 1] if i < last else eos
            word = words[i]
            _move(prev, states[i], nxt, word, -1, n_trans, n_out, n_emit, n_state)
            state_weights(prev, nxt, word, n_trans, n_out, n_emit, n_state, gamma, delta, weights)
            new = _draw(weights, n_hidden, uniforms[u])
            u += 1
            states[i] = new
            _move(prev, new, nxt, word, 1, n_trans, n_out, n_emit, n_state)


@njit(cache=True)
def initialise(
    words: np.ndarray,
    offsets: np.ndarray,
    sentences: np.ndarray,
    states: np.ndarray,
    n_trans: np.ndarray,
    n_out: np.ndarray,
    n_emit: np.ndarray,
    n_state: np.ndarray,
    gamma: float,
    delta: float,
    uniforms: np.ndarray,
) -> None:
    """Add ``sentences`` (not yet in the counts) to the counts, sampling their states in order.

    A position with ``states[i] ≥ 1`` keeps that state; one with ``states[i] = 0`` draws it from
    its A-11 conditional given the counts so far and its left neighbour only (the right one is
    not placed yet), ``∝ (N[p, s] + γ) (N[s, w] + δ) / (N[s] + Vδ)``, with ``uniforms[u]`` (one
    number per position, in order). The sentence-end transition is added after its last word.
    """
    n_hidden = n_trans.shape[0] - 2
    eos = n_hidden + 1
    v_delta = n_emit.shape[1] * delta
    weights = np.zeros(n_hidden + 1)
    u = 0
    for j in sentences:
        first, last = offsets[j], offsets[j + 1] - 1
        for i in range(first, last + 1):
            prev = states[i - 1] if i > first else 0
            word = words[i]
            if states[i] == 0:
                for s in range(1, n_hidden + 1):
                    weights[s] = (
                        (n_trans[prev, s] + gamma)
                        * (n_emit[s, word] + delta)
                        / (n_state[s] + v_delta)
                    )
                states[i] = _draw(weights, n_hidden, uniforms[u])
            u += 1
            cur = states[i]
            n_trans[prev, cur] += 1
            n_out[prev] += 1
            n_emit[cur, word] += 1
            n_state[cur] += 1
        n_trans[states[last], eos] += 1
        n_out[states[last]] += 1


@njit(cache=True)
def count(
    words: np.ndarray, offsets: np.ndarray, states: np.ndarray, n_hidden: int, n_words: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The count arrays ``(n_trans, n_out, n_emit, n_state)`` of a state assignment."""
    n_all = n_hidden + 2
    n_trans = np.zeros((n_all, n_all), dtype=np.int64)
    n_out = np.zeros(n_all, dtype=np.int64)
    n_emit = np.zeros((n_all, n_words), dtype=np.int64)
    n_state = np.zeros(n_all, dtype=np.int64)
    for j in range(offsets.shape[0] - 1):
        first, last = offsets[j], offsets[j + 1] - 1
        for i in range(first, last + 1):
            prev = states[i - 1] if i > first else 0
            n_trans[prev, states[i]] += 1
            n_out[prev] += 1
            n_emit[states[i], words[i]] += 1
            n_state[states[i]] += 1
        n_trans[states[last], n_hidden + 1] += 1
        n_out[states[last]] += 1
    return n_trans, n_out, n_emit, n_state


@njit(cache=True)
def _transition_row_term(n_trans: np.ndarray, n_out: np.ndarray, row: int, gamma: float) -> float:
    """Row i's factor of the collapsed joint, ``log Γ(Tγ)/Γ(N_i· + Tγ) Π_j Γ(N_ij + γ)/Γ(γ)``."""
    n_hidden = n_trans.shape[0] - 2
    t_gamma = (n_hidden + 1) * gamma
    term = math.lgamma(t_gamma) - math.lgamma(n_out[row] + t_gamma)
    for j in range(1, n_hidden + 2):
        if n_trans[row, j] > 0:
            term += math.lgamma(n_trans[row, j] + gamma) - math.lgamma(gamma)
    return term


@njit(cache=True)
def _swap_word(
    word: int,
    x: int,
    y: int,
    positions: np.ndarray,
    first: int,
    stop: int,
    words: np.ndarray,
    is_first: np.ndarray,
    is_last: np.ndarray,
    states: np.ndarray,
    n_trans: np.ndarray,
    n_out: np.ndarray,
    n_emit: np.ndarray,
    n_state: np.ndarray,
    touched: np.ndarray,
) -> None:
    """Relabel x ↔ y on the tokens ``positions[first:stop]`` of ``word`` in state x or y.

    ``positions[first:stop]`` are the token indices of ``word`` that are being sampled (all of
    a sentence's tokens or none), and the counts are updated. The move is its own inverse. Rows
    of ``n_trans`` that change are flagged in ``touched``.
    """
    eos = n_trans.shape[0] - 1
    for sign in (-1, 1):
        for p in range(first, stop):
            i = positions[p]
            s = states[i]
            if s != x and s != y:
                continue
            prev = 0 if is_first[i] else states[i - 1]
            n_trans[prev, s] += sign
            n_out[prev] += sign
            touched[prev] = True
            if is_last[i]:
                nxt = eos
            else:
                nxt = states[i + 1]
                if words[i + 1] == word and (nxt == x or nxt == y):
                    continue  # that transition is the next token's incoming one
            n_trans[s, nxt] += sign
            n_out[s] += sign
            touched[s] = True
        if sign == -1:
            x_to_y, y_to_x = 0, 0
            for p in range(first, stop):
                i = positions[p]
                if states[i] == x:
                    states[i] = y
                    x_to_y += 1
                elif states[i] == y:
                    states[i] = x
                    y_to_x += 1
            n_emit[x, word] += y_to_x - x_to_y
            n_emit[y, word] += x_to_y - y_to_x
            n_state[x] += y_to_x - x_to_y
            n_state[y] += x_to_y - y_to_x


@njit(cache=True)
def type_moves(
    words: np.ndarray,
    is_first: np.ndarray,
    is_last: np.ndarray,
    positions: np.ndarray,
    word_offsets: np.ndarray,
    states: np.ndarray,
    n_trans: np.ndarray,
    n_out: np.ndarray,
    n_emit: np.ndarray,
    n_state: np.ndarray,
    gamma: float,
    delta: float,
    uniforms: np.ndarray,
) -> int:
    """Metropolis–Hastings moves that swap two states on all sampled tokens of one word type.

    Token-level Gibbs moves one token at a time, so it cannot empty a state that holds a whole
    word type in the wrong place (e.g. a particle that P3C put in a concept state): every single
    token move breaks two deterministic transitions. This move relabels x ↔ y on every token of
    word v that is being sampled and is in x or y at once. ``positions[word_offsets[v]:…]`` are
    the sampled tokens of v (every token in :meth:`~cogarch.language.bhmm.BHMM.fit`; those of
    the new and rejuvenated sentences in an online update, the others keep their states). For
    each word and each triple of ``uniforms`` (shape ``(V, n_moves, 3)``): x is a uniformly
    chosen state among those the sampled tokens of v occupy, y a uniformly chosen other state;
    the swap is an involution that keeps the number of occupied states, so the proposal is
    symmetric and the acceptance is ``min(1, P(s', w) / P(s, w))``, the exact collapsed joint
    ratio (the emission factor in O(1), transition rows recomputed only where they changed).
    The target is the Gibbs sweep's, so mixing the two keeps the posterior of §3.4.2 intact.
    Returns the number of accepted moves.
    """
    n_hidden = n_trans.shape[0] - 2
    if n_hidden < 2:
        return 0
    n_words = n_emit.shape[1]
    v_delta = n_words * delta
    touched = np.zeros(n_hidden + 2, dtype=np.bool_)
    row_terms = np.zeros(n_hidden + 1)  # cached transition factors of the current state
    new_rows = np.zeros(n_hidden + 1)
    for row in range(n_hidden + 1):
        row_terms[row] = _transition_row_term(n_trans, n_out, row, gamma)
    occupied = np.zeros(n_hidden + 1, dtype=np.int64)
    sampled = np.zeros(n_hidden + 1, dtype=np.int64)  # sampled tokens of v per state
    accepted = 0
    for v in range(n_words):
        first, stop = word_offsets[v], word_offsets[v + 1]
        if stop == first:
            continue
        sampled[:] = 0
        for p in range(first, stop):
            sampled[states[positions[p]]] += 1
        for r in range(uniforms.shape[1]):
            n_occupied = 0
            for s in range(1, n_hidden + 1):
                if sampled[s] > 0:
                    occupied[n_occupied] = s
                    n_occupied += 1
            x = occupied[min(int(uniforms[v, r, 0] * n_occupied), n_occupied - 1)]
            y = 1 + min(int(uniforms[v, r, 1] * (n_hidden - 1)), n_hidden - 2)
            if y >= x:
                y += 1
            # emission factor: a_x tokens move x → y and a_y move y → x
            moved = sampled[y] - sampled[x]
            n_x, n_y = n_emit[x, v], n_emit[y, v]
            new_x, new_y = n_state[x] + moved, n_state[y] - moved
            delta_log = (
                math.lgamma(n_state[x] + v_delta)
                + math.lgamma(n_state[y] + v_delta)
                - math.lgamma(new_x + v_delta)
                - math.lgamma(new_y + v_delta)
            ) + (  # exactly 0 when every token of v is sampled (the two entries trade values)
                (math.lgamma(n_x + moved + delta) - math.lgamma(n_x + delta))
                + (math.lgamma(n_y - moved + delta) - math.lgamma(n_y + delta))
            )
            touched[:] = False
            _swap_word(
                v, x, y, positions, first, stop, words, is_first, is_last, states,
                n_trans, n_out, n_emit, n_state, touched,
            )  # fmt: skip
            for row in range(n_hidden + 1):
                if touched[row]:
                    new_rows[row] = _transition_row_term(n_trans, n_out, row, gamma)
                    delta_log += new_rows[row] - row_terms[row]
            if delta_log >= 0.0 or uniforms[v, r, 2] < math.exp(delta_log):
                accepted += 1
                sampled[x], sampled[y] = sampled[y], sampled[x]
                for row in range(n_hidden + 1):
                    if touched[row]:
                        row_terms[row] = new_rows[row]
            else:
                _swap_word(
                    v, x, y, positions, first, stop, words, is_first, is_last, states,
                    n_trans, n_out, n_emit, n_state, touched,
                )  # fmt: skip
    return accepted
