"""The gravitropic spring-pendulum (3.5)-(3.11) of the thesis and its closed-form checks."""
