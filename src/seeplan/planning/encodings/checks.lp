% checks.lp -- the feasibility checks of the external predicates.
%
% Input : externals unstackable/4 and blocks/2 (assigned by the strategy; false
%         by default, i.e. the check passes), in_front/2, move/4, moved/2, dest/2,
%         tcell/3, ori_is/3
% Output: stack_check(O,R,L,Rp,t)    move(O,L,R) at t needs unstackable_ext(O,R,L,Rp)
%         reach_check(B,Cb,Rb,K,C,t) a move at t needs reach_blocked_ext(B,Cb,Rb,X,C,_):
%                                    object B, lying Rb at table cell Cb, stands in front
%                                    of the reached cell C; K is pick (X is the moved
%                                    object) or dest (X is the destination), so the atoms
%                                    do not multiply by every object X could be
% These atoms are the checks of seeplan.world.checks.move_checks, tested equal to it.
%
% reach_blocked_ext(B,Cb,Rb,O,C,R) = in_front(Cb,C) & blocks(B,Rb): in_front is
% grid geometry (free knowledge); blocks(B,Rb) needs B's shape from perception.
% INT's knowledge.lp reads stack_check/5 and reach_check/6.

#program base.
#external unstackable(O,R,P,Rp) : object(O), object(P), O != P, orient(R), orient(Rp).
#external blocks(B,R) : object(B), orient(R).

#program step(t).

% A stack onto object L lying in orientation Rp needs a stability check.
stack_check(O,R,L,Rp,t) :- move(O,L,R,t), object(L), ori_is(L,Rp,t-1).

% Reaching the moved object O at table cell Co: every other object B whose
% table cell is in front of Co must be checked.  (B is not the moved object:
% one move per step, so "not moved(B,t)".)
reached(pick,Co,t) :- moved(O,t), tcell(O,Co,t-1).

% Reaching the destination: its table cell Cd (the cell itself, or the cell
% under the object placed upon).
reached(dest,L,t) :- dest(L,t), cell(L).
reached(dest,C,t) :- dest(L,t), object(L), tcell(L,C,t-1).

% (front/4 first: joined in one rule, the grounder's order costs a minute
% on a 50x50 grid.)
front(K,Cb,C,t) :- reached(K,C,t), in_front(Cb,C).
reach_check(B,Cb,Rb,K,C,t) :- front(K,Cb,C,t), tcell(B,Cb,t-1), not moved(B,t), ori_is(B,Rb,t-1).

% nonexecutable move(obj,obj',orient) if ori_is(obj')=orient'
%     where unstackable_ext(obj,orient,obj',orient')
:- stack_check(O,R,L,Rp,t), unstackable(O,R,L,Rp).

% nonexecutable move(obj,loc,orient) if is_below(Cb,B) & ori_is(B)=Rb & is_below(C,obj)
%     where reach_blocked_ext(B,Cb,Rb,obj,C,_)     (and likewise for the destination)
:- reach_check(B,_,Rb,_,_,t), blocks(B,Rb).
