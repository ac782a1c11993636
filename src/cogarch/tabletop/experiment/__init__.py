"""The paper's experiment (§4): protocol, evaluations, results, figures and report."""
