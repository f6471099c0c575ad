% goal.lp -- the goal test of the query, for the current horizon only.
%
% Input : goal_below/2, goal_at/2, goal_ori/2 (facts), tcell/3, below/3, is_at/3, ori_is/3
%         external idle_ok (actions.lp);
%         externals drop_goal(below(L,O)), drop_goal(at(O,L)), drop_goal(ori(O,R)):
%         a goal conjunct left out (false by default; explanations assume them)
% Output: goal_unmet/1; external query/1 switches the test on at horizon t.

#program base.
#external drop_goal(below(L,O)) : goal_below(L,O).
#external drop_goal(at(O,L))    : goal_at(O,L).
#external drop_goal(ori(O,R))   : goal_ori(O,R).

#program state(t).
goal_unmet(t) :- goal_below(L,O), cell(L),   not tcell(O,L,t),  not drop_goal(below(L,O)).
goal_unmet(t) :- goal_below(L,O), object(L), not below(L,O,t), not drop_goal(below(L,O)).
goal_unmet(t) :- goal_at(O,L),    not is_at(O,L,t),  not drop_goal(at(O,L)).
goal_unmet(t) :- goal_ori(O,R),   not ori_is(O,R,t), not drop_goal(ori(O,R)).

#program check(t).
#external query(t).

% maxstep: goal  -- the goal holds after the last step ...
:- query(t), goal_unmet(t).
% ... and at no earlier time, so no plan is a padded copy of a shorter one
% (with idle steps, a shorter plan is the horizon's by right: the idle steps
% pad it, and they come last).
:- query(t), not goal_unmet(T), T = 0..t-1, not idle_ok.

