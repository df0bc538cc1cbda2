"""Evaluating a limiter profile: the held-out episodes against Table 1 and cN (:mod:`.episodes`), and the
tuned-or-not verdict on their result (:mod:`.verdict`)."""
