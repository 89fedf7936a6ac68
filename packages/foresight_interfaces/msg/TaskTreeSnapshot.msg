# The latest state of every task of one task tree (e.g. a projected run's whole tree).
string tree_id
TaskTreeEvent[] tasks
