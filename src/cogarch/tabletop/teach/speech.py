"""The robot's voice: espeak-ng speaks its sentences and questions (``cogarch teach --voice``).

The voice is the language's (the lexicon's ``voice``). For Japanese the romanized words are
written in katakana for espeak-ng's Japanese voice
(:func:`~cogarch.tabletop.language.japanese.romaji_to_kana`; the particles は / へ as pronounced, ワ
/ エ); other languages are spoken as written. With a sound device (an ALSA playback device or a
PulseAudio / PipeWire socket) the sentence is played; without one it is written as a WAV file
into ``RUN/speech/``. Speaking runs on one background thread, so that the person's next step does
not wait for it.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from concurrent.futures import Future, ThreadPoolExecutor
from pathlib import Path

from cogarch.errors import InputError
from cogarch.tabletop.language.japanese import romaji_to_kana, tokenize

__all__ = ["Voice", "has_sound_device", "speakable"]

_SPOKEN_PARTICLES = {"ha": "ワ", "he": "エ"}


def has_sound_device() -> bool:
    """Whether sound can be played here (ALSA playback device or a sound server's socket)."""
    runtime = os.environ.get("XDG_RUNTIME_DIR")
    return (
        any(Path("/dev/snd").glob("pcmC*D*p"))
        or bool(os.environ.get("PULSE_SERVER"))
        or (runtime is not None and (Path(runtime) / "pulse" / "native").exists())
    )


def speakable(sentence: str, voice: str = "ja") -> str:
    """What espeak-ng's ``voice`` is given to say ``sentence``: for the Japanese voice the
    romanized sentence in katakana, word by word; for another voice the sentence itself."""
    if voice != "ja":
        return sentence
    kana = [_SPOKEN_PARTICLES.get(w) or romaji_to_kana(w) or w for w in tokenize(sentence)]
    return " ".join(kana) + ("?" if sentence.rstrip().endswith("?") else "")


class Voice:
    """espeak-ng behind a one-thread queue; :meth:`close` waits for what is still being said."""

    def __init__(
        self, run_dir: str | Path, voice: str = "ja", executable: str = "espeak-ng"
    ) -> None:
        found = shutil.which(executable)
        if found is None:
            raise InputError(
                f"--voice needs {executable} (Debian: apt-get install espeak-ng); not found"
            )
        self.executable = found
        self.voice = voice
        self.folder = Path(run_dir) / "speech"
        self.plays = has_sound_device()
        self._queue = ThreadPoolExecutor(max_workers=1, thread_name_prefix="voice")

    def say(self, sentence: str, name: str) -> Future[Path | None]:
        """Speak ``sentence``; the future gives the WAV written (None when played)."""
        return self._queue.submit(self._speak, speakable(sentence, self.voice), name)

    def _speak(self, text: str, name: str) -> Path | None:
        command = [self.executable, "-v", self.voice]
        if self.plays:
            subprocess.run([*command, text], check=True, capture_output=True, timeout=30)
            return None
        self.folder.mkdir(parents=True, exist_ok=True)
        wav, partial = self.folder / f"{name}.wav", self.folder / f".{name}.wav.tmp"
        subprocess.run(
            [*command, "-w", str(partial), text], check=True, capture_output=True, timeout=30
        )
        os.replace(partial, wav)  # a WAV appears whole or not at all
        return wav

    def close(self) -> None:
        self._queue.shutdown(wait=True)
