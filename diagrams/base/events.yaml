# Base of the loads-that-come-and-go scenarios (diagrams/events/): the default
# robot side (realistic sensors, the change detector, the scheduler re-targeted
# on every confirmed change) and one seed for all of them.
random_seed: 7
