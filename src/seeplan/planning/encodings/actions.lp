% actions.lp -- the action move(obj,loc,orient): effects, inertia, preconditions.
%
% Input : object/1, loc/1, orient/1, is_at/3, ori_is/3, below/3 at time t-1;
%         external step_on(t): step t is within the horizon being solved
% Output: move(O,L,R,t)  the action executed between time t-1 and t;
%         moved(O,t), dest(L,t): its object and its destination
%         is_at/3, ori_is/3 at time t

#program step(t).
#external step_on(t).

% Exactly one action per step (no concurrency, no no-op): the horizon is the plan length.
% Steps grounded beyond the horizon being solved are switched off (no action, inertia only).
1 { move(O,L,R,t) : object(O), loc(L), orient(R), O != L } 1 :- step_on(t).
moved(O,t) :- move(O,_,_,t).
% the destination of step t (a projection: the constraints below join on it, not on every move)
dest(L,t) :- move(_,L,_,t).

% move(obj,loc,orient) causes is_at(obj)=loc
is_at(O,L,t)  :- move(O,L,_,t).
% move(obj,loc,orient) causes ori_is(obj)=orient
ori_is(O,R,t) :- move(O,_,R,t).

% inertial is_at, ori_is: fluents keep their values unless caused otherwise
is_at(O,L,t)  :- is_at(O,L,t-1),  not moved(O,t).
ori_is(O,R,t) :- ori_is(O,R,t-1), not moved(O,t).

% nonexecutable move(obj,loc,orient) if is_at(obj)=loc
:- move(O,L,_,t), is_at(O,L,t-1).
% nonexecutable move(obj,loc,orient) if is_at(obj')=obj          (something is on obj)
:- moved(O,t), is_at(_,O,t-1).
% nonexecutable move(obj,loc,orient) if is_at(obj')=loc          (loc is taken)
:- dest(L,t), is_at(_,L,t-1).
% nonexecutable move(obj,loc,orient) if is_below(obj,loc)        (loc is above obj)
:- move(O,L,_,t), below(O,L,t-1).
