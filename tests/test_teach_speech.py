"""The robot's voice (cogarch.tabletop.teach.speech): kana for espeak-ng, a WAV without a sound
device."""

from __future__ import annotations

import os
import shutil
import wave
from pathlib import Path

import pytest

from cogarch.errors import InputError
from cogarch.tabletop.teach.speech import Voice, speakable


def test_sentences_are_written_in_kana_for_the_japanese_voice() -> None:
    assert speakable("kore ha nani?") == "コレ ワ ナニ?"  # は as pronounced
    assert speakable("boru wo hutta ne") == "ボル ヲ フッタ ネ"
    assert speakable("robot") == "robot"  # not romaji: left for the voice to spell


def test_without_a_sound_device_the_voice_writes_a_wav(tmp_path: Path) -> None:
    if shutil.which("espeak-ng") is None:
        if os.environ.get("CI") == "true":
            pytest.fail("espeak-ng is missing on CI (make system installs it)")
        pytest.skip("espeak-ng is not installed")
    voice = Voice(tmp_path)
    voice.plays = False  # as on a machine without sound, whatever this one has
    try:
        wav = voice.say("boru wo nigitta ne", "e001_learnt").result(timeout=60)
    finally:
        voice.close()
    assert wav == tmp_path / "speech" / "e001_learnt.wav"
    with wave.open(str(wav)) as sound:
        seconds = sound.getnframes() / sound.getframerate()
    assert 0.5 < seconds < 10
    assert [p.name for p in wav.parent.iterdir()] == ["e001_learnt.wav"]  # no partial file


def test_a_missing_espeak_is_one_clear_error(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="--voice needs no-such-espeak"):
        Voice(tmp_path, executable="no-such-espeak")
